# sextant::launcher: child processes by pid and the SHM files of a run (`sextant run`,
# `sextant campaign`). No DDS. Not installed: the programs' own part.
sextant_library(launcher INTERNAL PRIVATE sextant::base sextant::app spdlog::spdlog)
