# sextant-agent: one process per agent. Built next to the `sextant` binary, which launches it.
add_library(sextant_agent_node STATIC agent_node.cpp)
sextant_warnings(sextant_agent_node)
target_include_directories(sextant_agent_node PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sextant_agent_node PUBLIC sextant::dds PRIVATE spdlog::spdlog)

add_executable(sextant-agent main.cpp)
sextant_warnings(sextant-agent)
target_link_libraries(sextant-agent PRIVATE sextant_agent_node CLI11::CLI11 spdlog::spdlog)
set_target_properties(sextant-agent PROPERTIES
  RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/coordinator)
