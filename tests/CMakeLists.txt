# Unit tests mirror common/sextant/core/<module>.cpp: tests/unit/<module>_test.cpp, one
# program each, registered by sextant_test (cmake/SextantHelpers.cmake).
file(GLOB SEXTANT_UNIT_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/*_test.cpp)
foreach(source ${SEXTANT_UNIT_TESTS})
  get_filename_component(name ${source} NAME_WE)
  sextant_test(${name} SOURCES ${source} LIBS sextant::core LABELS unit)
endforeach()

# Tests that run the `sextant` binary (bad input, outputs contract, gallery).
file(GLOB SEXTANT_CLI_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*_test.cpp)
foreach(source ${SEXTANT_CLI_TESTS})
  get_filename_component(name ${source} NAME_WE)
  sextant_test(${name} SOURCES ${source} LIBS sextant::core nlohmann_json::nlohmann_json
    LABELS cli)
  add_dependencies(${name} sextant)
  target_compile_definitions(${name} PRIVATE SEXTANT_CLI="$<TARGET_FILE:sextant>")
endforeach()
