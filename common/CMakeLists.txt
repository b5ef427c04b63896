# common/: one folder per concept, each its own library (cmake/SextantHelpers.cmake
# sextant_library), dependencies pointing down this list. None of them includes a DDS header.
add_subdirectory(base)      # sextant::base      errors and programmer-error checks
add_subdirectory(geometry)  # sextant::geometry  P(g), SO(2)/SO(3), graphs and incidence
add_subdirectory(record)    # sextant::record    the channels of a run, MCAP writer and reader
add_subdirectory(rigidity)  # sextant::rigidity  rank tests, cycles, components, enforcement
add_subdirectory(model)     # sextant::model     laws, dynamics, world, noise, faults, step loop
add_subdirectory(formats)   # sextant::formats   formation and scenario files
add_subdirectory(generate)  # sextant::generate  generated formations: Henneberg, lattices, clusters
add_subdirectory(app)       # sextant::app       what every program shares: exit codes, data files

# sextant::core: the mathematics and models as one target (every concept above).
add_library(sextant_core INTERFACE)
add_library(sextant::core ALIAS sextant_core)
set_target_properties(sextant_core PROPERTIES EXPORT_NAME core)
target_link_libraries(sextant_core INTERFACE sextant::base sextant::geometry sextant::record
  sextant::rigidity
  sextant::model sextant::formats sextant::generate)
sextant_install_library(sextant_core)

# sextant::dds: DDS glue shared by agent and coordinator (participants, QoS, topics).
if(SEXTANT_BUILD_DDS)
  add_subdirectory(dds)
endif()
