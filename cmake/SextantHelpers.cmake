# Project-wide helpers: warnings and one-line test registration (as Ceres' ceres_test).

# Nothing built carries the path of the source or the build tree (SEXTANT_DEMAND's __FILE__,
# for one): an installed or packaged tree neither depends on those trees nor names them
# (docs/install.md). The build tree's map comes last, so it wins where it lies inside the
# source tree.
add_compile_options("-ffile-prefix-map=${PROJECT_SOURCE_DIR}/="
                    "-ffile-prefix-map=${PROJECT_BINARY_DIR}/=")

function(sextant_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor)
endfunction()

# sextant_test(NAME SOURCES... [LIBS libs...] [LABELS labels...])
# Builds tests/<dir>/<NAME>.cpp against GoogleTest and registers every TEST with ctest.
function(sextant_test name)
  cmake_parse_arguments(ARG "" "RESOURCE_LOCK" "SOURCES;LIBS;LABELS" ${ARGN})
  if(NOT ARG_SOURCES)
    set(ARG_SOURCES ${name}.cpp)
  endif()
  add_executable(${name} ${ARG_SOURCES})
  sextant_warnings(${name})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest_main GTest::gmock)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)  # support/*.h
  target_compile_definitions(${name} PRIVATE
    SEXTANT_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    SEXTANT_BINARY_DIR="${PROJECT_BINARY_DIR}")
  include(GoogleTest)
  # RESOURCE_LOCK: the test cases share something (a DDS domain) and must not run together.
  if(ARG_RESOURCE_LOCK)
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "${ARG_LABELS}"
      RESOURCE_LOCK ${ARG_RESOURCE_LOCK})
  else()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "${ARG_LABELS}")
  endif()
endfunction()

# Where an installed prefix P holds what (docs/install.md). The programs find their data as
# <exe dir>/../share/sextant (sextant::app data_dir()), so bin and share/sextant are fixed.
set(SEXTANT_INSTALL_BINDIR bin)
set(SEXTANT_INSTALL_LIBDIR lib)
set(SEXTANT_INSTALL_INCLUDEDIR include)
set(SEXTANT_INSTALL_DATADIR share/sextant)
set(SEXTANT_INSTALL_CMAKEDIR lib/cmake/sextant)

# sextant_library(NAME [INTERNAL] [PUBLIC deps...] [PRIVATE deps...])
# One library per concept folder (common/<NAME>, agent, ...): target sextant_<NAME>, alias
# sextant::<NAME>, sources src/*.cpp, public headers include/sextant/<NAME>/*.h (the only
# include path consumers get); headers in src/ are internal to the folder. Unless INTERNAL,
# the library and its public headers are installed (component development) and exported as
# sextant::<NAME> by the package config (deploy/CMakeLists.txt).
function(sextant_library name)
  cmake_parse_arguments(ARG "INTERNAL" "" "PUBLIC;PRIVATE" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
  add_library(sextant_${name} ${sources})
  add_library(sextant::${name} ALIAS sextant_${name})
  sextant_warnings(sextant_${name})
  set_target_properties(sextant_${name} PROPERTIES EXPORT_NAME ${name}
    POSITION_INDEPENDENT_CODE ON)
  target_include_directories(sextant_${name}
    PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
           $<INSTALL_INTERFACE:${SEXTANT_INSTALL_INCLUDEDIR}>
    PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_link_libraries(sextant_${name} PUBLIC ${ARG_PUBLIC} PRIVATE ${ARG_PRIVATE})
  if(NOT ARG_INTERNAL)
    sextant_install_library(sextant_${name})
    install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/include/
      DESTINATION ${SEXTANT_INSTALL_INCLUDEDIR} COMPONENT development)
  endif()
endfunction()

# sextant_install_library(TARGET): installs a library into the export set sextantTargets.
# The libraries are static: the package config finds their private dependencies too.
function(sextant_install_library target)
  install(TARGETS ${target} EXPORT sextantTargets
    ARCHIVE DESTINATION ${SEXTANT_INSTALL_LIBDIR} COMPONENT development)
endfunction()

# sextant_install_program(TARGET): a program of the user's (component runtime, P/bin).
function(sextant_install_program target)
  install(TARGETS ${target} RUNTIME DESTINATION ${SEXTANT_INSTALL_BINDIR} COMPONENT runtime)
endfunction()
