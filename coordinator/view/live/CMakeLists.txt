# sextant::view_live: the live source of `sextant view` (DDS telemetry -> the run's channels).
add_library(sextant_view_live STATIC src/live_source.cpp)
add_library(sextant::view_live ALIAS sextant_view_live)
sextant_warnings(sextant_view_live)
target_include_directories(sextant_view_live PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(sextant_view_live PUBLIC sextant::view sextant::dds sextant::record
  PRIVATE sextant::model sextant::rigidity spdlog::spdlog)
