# sextant::world: the simulated world's parts (roster, lockstep round, hold, statistics), its
# wiring (WorldNode) and its DDS transport; sextant-world is the main over them.
sextant_library(world INTERNAL PUBLIC sextant::dds sextant::launcher PRIVATE spdlog::spdlog)

add_executable(sextant-world main.cpp)
sextant_warnings(sextant-world)
target_link_libraries(sextant-world PRIVATE sextant::world sextant::plan)
set_target_properties(sextant-world PROPERTIES
  RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/coordinator)
sextant_install_program(sextant-world)
