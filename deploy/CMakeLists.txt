# Sextant's data files: DDS profiles, the scenario gallery, formations and the plot scripts.
# Installed to <prefix>/share/sextant; the build tree gets the same layout in
# build/share/sextant, so that programs find their data beside themselves (sextant::app
# data_dir()) in both, never through a path of the source tree.
set(SEXTANT_DATA_SUBDIRS profiles scenarios formations plots foxglove)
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
  ${PROJECT_SOURCE_DIR}/cmake/FindLibdeflate.cmake
  DESTINATION ${SEXTANT_INSTALL_CMAKEDIR} COMPONENT development)

# Debian packages (`cpack -G DEB` in the build tree, docs/install.md): sextant (component
# runtime: the programs and share/sextant under /usr; Depends from dpkg-shlibdeps) and
# sextant-dev (component development: headers, static libraries, the CMake package; Depends
# by hand on the -dev packages whose CMake packages sextantConfig.cmake finds, checked by the
# test install.deb).
set(CPACK_PACKAGE_NAME sextant)
set(CPACK_PACKAGE_VENDOR "Sextant")
set(CPACK_PACKAGE_CONTACT "Sextant maintainers <sextant@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
  "bearing-only formation control: rigidity toolkit and multi-process DDS runtime")
set(CPACK_PACKAGE_DESCRIPTION "Sextant analyses the bearing rigidity of formations and runs \
bearing-only formation control (Zhao & Zelazo law (19)) with every agent its own process over \
Fast DDS, a simulated world process, faults and plots.")
set(CPACK_PACKAGE_HOMEPAGE_URL "https://localhost/sextant")
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_COMPONENTS_ALL runtime development)
set(CPACK_DEB_COMPONENT_INSTALL ON)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_RUNTIME_PACKAGE_NAME sextant)
set(CPACK_DEBIAN_RUNTIME_PACKAGE_RECOMMENDS "python3, python3-matplotlib, python3-numpy")
set(CPACK_DEBIAN_DEVELOPMENT_PACKAGE_NAME sextant-dev)
set(CPACK_DEBIAN_DEVELOPMENT_PACKAGE_SECTION libdevel)
set(SEXTANT_DEV_DEPENDS "sextant (= ${PROJECT_VERSION})" "libeigen3-dev (>= 3.4)"
  libspdlog-dev libfmt-dev libyaml-cpp-dev libcli11-dev nlohmann-json3-dev libsuitesparse-dev
  libzstd-dev libdeflate-dev)
if(SEXTANT_BUILD_DDS)
  list(APPEND SEXTANT_DEV_DEPENDS libfastrtps-dev libfastcdr-dev)
endif()
list(JOIN SEXTANT_DEV_DEPENDS ", " CPACK_DEBIAN_DEVELOPMENT_PACKAGE_DEPENDS)
include(CPack)
