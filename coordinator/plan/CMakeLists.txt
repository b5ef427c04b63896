# sextant::plan: a distributed run planned once. The scenario, the command line's overrides and
# the environment (SEXTANT_DOMAIN) resolved into one plan (mode, domain, discovery, topics,
# scheduling, the processes' command lines), used by `sextant run`, `campaign
# --distributed`, sextant-world and the Python module. Not installed: the programs' own part.
sextant_library(plan INTERNAL PUBLIC sextant::core sextant::dds sextant::launcher)
