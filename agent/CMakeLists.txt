# sextant::agent: the agent process as a library (the Controller interface, agent_main), so
# that an agent program is its law and a three-line main (docs/extending.md). Its public
# headers name no DDS type: the agent's logic (agent_logic.h), its DDS transport and AgentNode
# are internal (src/), and sextant::dds is a private dependency (linked, not included).
sextant_library(agent PUBLIC sextant::core sextant::app PRIVATE sextant::dds spdlog::spdlog)

# sextant-agent: the paper's laws. Built next to the `sextant` binary, which launches it.
add_executable(sextant-agent main.cpp)
sextant_warnings(sextant-agent)
target_link_libraries(sextant-agent PRIVATE sextant::agent)
set_target_properties(sextant-agent PROPERTIES
  RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/coordinator)
sextant_install_program(sextant-agent)
