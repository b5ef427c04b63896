# coordinator/: the launcher (processes of a run), the run plan, the simulated world
# (sextant-world), the user's CLI (sextant) and the server of `sextant view`.
add_subdirectory(launcher)
if(SEXTANT_BUILD_VIEW)
  add_subdirectory(view)
endif()
if(SEXTANT_BUILD_DDS AND TARGET sextant::dds)
  add_subdirectory(plan)
  add_subdirectory(world)
endif()
add_subdirectory(cli)
