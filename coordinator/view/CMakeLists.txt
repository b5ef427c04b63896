# sextant::view: the server of `sextant view` (Boost.Beast from Debian's Boost 1.74, header
# only): the Foxglove WebSocket protocol as values, the HTTP + WebSocket server, the replay
# player over a recording (the MCAP reader of sextant::record). No DDS; the live source (DDS
# telemetry -> the run's channels) is sextant::view_live in live/.
find_package(Boost 1.74 REQUIRED)
find_package(Threads REQUIRED)
sextant_library(view INTERNAL
  PUBLIC sextant::base sextant::record nlohmann_json::nlohmann_json
  PRIVATE spdlog::spdlog Boost::headers Threads::Threads)
if(SEXTANT_BUILD_DDS AND TARGET sextant::dds)
  add_subdirectory(live)
endif()
