# coordinator/: the launcher (processes of a run), the run plan, the simulated world
# (sextant-world) and the user's CLI (sextant).
add_subdirectory(launcher)
if(SEXTANT_BUILD_DDS AND TARGET sextant::dds)
  add_subdirectory(plan)
  add_subdirectory(world)
endif()
add_subdirectory(cli)
