# sextant (the CLI) and, with DDS, sextant-world (the simulated world process).
file(GLOB SEXTANT_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cpp)
add_library(sextant_cli_commands STATIC ${SEXTANT_CLI_SOURCES} rigidity_gate.cpp)
sextant_warnings(sextant_cli_commands)
target_include_directories(sextant_cli_commands PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sextant_cli_commands PUBLIC sextant::core CLI11::CLI11 spdlog::spdlog
  nlohmann_json::nlohmann_json)
target_compile_definitions(sextant_cli_commands PUBLIC
  SEXTANT_PLOT_SCRIPT_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
if(SEXTANT_BUILD_DDS AND TARGET sextant::dds)
  target_link_libraries(sextant_cli_commands PUBLIC sextant::dds)
  target_compile_definitions(sextant_cli_commands PUBLIC SEXTANT_HAVE_DDS=1)
endif()

add_executable(sextant main.cpp)
sextant_warnings(sextant)
target_link_libraries(sextant PRIVATE sextant_cli_commands)
