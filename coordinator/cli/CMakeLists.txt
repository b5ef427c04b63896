# sextant: the user's CLI, one cmd_<name>.cpp per sub-command, main.cpp wiring them.
file(GLOB SEXTANT_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM SEXTANT_CLI_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
# Commands that need DDS (declared under SEXTANT_HAVE_DDS in cli.h).
if(NOT (SEXTANT_BUILD_DDS AND TARGET sextant::dds))
  list(FILTER SEXTANT_CLI_SOURCES EXCLUDE REGEX "cmd_(run|monitor|security)\\.cpp$")
endif()
add_library(sextant_cli_commands STATIC ${SEXTANT_CLI_SOURCES})
sextant_warnings(sextant_cli_commands)
target_include_directories(sextant_cli_commands PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sextant_cli_commands PUBLIC sextant::core sextant::app sextant::launcher
  CLI11::CLI11 spdlog::spdlog nlohmann_json::nlohmann_json PRIVATE yaml-cpp)
if(SEXTANT_BUILD_DDS AND TARGET sextant::dds)
  target_link_libraries(sextant_cli_commands PUBLIC sextant::dds sextant::plan)
  target_compile_definitions(sextant_cli_commands PUBLIC SEXTANT_HAVE_DDS=1)
endif()

add_executable(sextant main.cpp)
sextant_warnings(sextant)
set_target_properties(sextant PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/coordinator)
target_link_libraries(sextant PRIVATE sextant_cli_commands)
sextant_install_program(sextant)
