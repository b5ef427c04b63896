# sextant (the CLI) and, with DDS, sextant-world (the simulated world process).
file(GLOB SEXTANT_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cpp)
# Commands that need DDS (declared under SEXTANT_HAVE_DDS in cli.h).
if(NOT (SEXTANT_BUILD_DDS AND TARGET sextant::dds))
  list(FILTER SEXTANT_CLI_SOURCES EXCLUDE REGEX "cmd_(run|monitor)\\.cpp$")
endif()
add_library(sextant_cli_commands STATIC ${SEXTANT_CLI_SOURCES} rigidity_gate.cpp)
sextant_warnings(sextant_cli_commands)
target_include_directories(sextant_cli_commands PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sextant_cli_commands PUBLIC sextant::core CLI11::CLI11 spdlog::spdlog
  nlohmann_json::nlohmann_json)
target_compile_definitions(sextant_cli_commands PUBLIC
  SEXTANT_PLOT_SCRIPT_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
  SEXTANT_BENCH_DIR="${PROJECT_BINARY_DIR}/bench")
if(SEXTANT_BUILD_DDS AND TARGET sextant::dds)
  target_link_libraries(sextant_cli_commands PUBLIC sextant::dds)
  target_compile_definitions(sextant_cli_commands PUBLIC SEXTANT_HAVE_DDS=1)
endif()

add_executable(sextant main.cpp)
sextant_warnings(sextant)
target_link_libraries(sextant PRIVATE sextant_cli_commands)

# sextant-world: the simulated world process of `sextant run` (built next to `sextant`).
if(SEXTANT_BUILD_DDS AND TARGET sextant::dds)
  add_executable(sextant-world world_main.cpp world_node.cpp)
  sextant_warnings(sextant-world)
  target_link_libraries(sextant-world PRIVATE sextant::dds CLI11::CLI11 spdlog::spdlog)
endif()
