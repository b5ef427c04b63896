# Project-wide helpers: warnings and one-line test registration (as Ceres' ceres_test).

function(sextant_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor)
endfunction()

# sextant_test(NAME SOURCES... [LIBS libs...] [LABELS labels...])
# Builds tests/<dir>/<NAME>.cpp against GoogleTest and registers every TEST with ctest.
function(sextant_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  if(NOT ARG_SOURCES)
    set(ARG_SOURCES ${name}.cpp)
  endif()
  add_executable(${name} ${ARG_SOURCES})
  sextant_warnings(${name})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest_main GTest::gmock)
  target_compile_definitions(${name} PRIVATE
    SEXTANT_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    SEXTANT_BINARY_DIR="${PROJECT_BINARY_DIR}")
  include(GoogleTest)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "${ARG_LABELS}")
endfunction()
