# Sextant's data files: DDS profiles, the scenario gallery, formations and the plot scripts.
# Installed to <prefix>/share/sextant; the build tree gets the same layout in
# build/share/sextant, so that programs find their data beside themselves (sextant::app
# data_dir()) in both, never through a path of the source tree.
set(SEXTANT_DATA_SUBDIRS profiles scenarios formations plots)
set(SEXTANT_DATA_BUILD_DIR ${PROJECT_BINARY_DIR}/share/sextant)
set(outputs)
foreach(subdir IN LISTS SEXTANT_DATA_SUBDIRS)
  file(GLOB files CONFIGURE_DEPENDS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}
    ${CMAKE_CURRENT_SOURCE_DIR}/${subdir}/*)
  foreach(file IN LISTS files)
    add_custom_command(OUTPUT ${SEXTANT_DATA_BUILD_DIR}/${file}
      COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CMAKE_CURRENT_SOURCE_DIR}/${file}
        ${SEXTANT_DATA_BUILD_DIR}/${file}
      DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${file})
    list(APPEND outputs ${SEXTANT_DATA_BUILD_DIR}/${file})
  endforeach()
endforeach()
add_custom_target(sextant_data ALL DEPENDS ${outputs})
install(DIRECTORY ${SEXTANT_DATA_SUBDIRS} DESTINATION ${SEXTANT_INSTALL_DATADIR}
  COMPONENT runtime)

# The CMake package: find_package(sextant) in another project gives sextant::core,
# sextant::dds, sextant::agent (and the concept libraries they are made of) with their
# dependencies found (sextantConfig.cmake.in). Written into the build tree, installed into
# P/lib/cmake/sextant with the project's own FindSuiteSparseQR.cmake, which the static
# libraries' private dependency on SuiteSparse needs.
include(CMakePackageConfigHelpers)
configure_package_config_file(sextantConfig.cmake.in
  ${PROJECT_BINARY_DIR}/cmake/sextantConfig.cmake
  INSTALL_DESTINATION ${SEXTANT_INSTALL_CMAKEDIR} PATH_VARS SEXTANT_INSTALL_DATADIR)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/cmake/sextantConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(EXPORT sextantTargets NAMESPACE sextant:: DESTINATION ${SEXTANT_INSTALL_CMAKEDIR}
  COMPONENT development)
install(FILES ${PROJECT_BINARY_DIR}/cmake/sextantConfig.cmake
  ${PROJECT_BINARY_DIR}/cmake/sextantConfigVersion.cmake
  ${PROJECT_SOURCE_DIR}/cmake/FindSuiteSparseQR.cmake
  DESTINATION ${SEXTANT_INSTALL_CMAKEDIR} COMPONENT development)
