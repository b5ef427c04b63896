# The Python module (docs/python.md): `import sextant`. The extension _sextant (pybind11, from
# Debian) over the same libraries as the programs, and the pure-Python package around it. The
# build tree mirrors an installed prefix P: build/lib/python3/dist-packages/sextant holds what
# P/lib/python3/dist-packages/sextant does (Debian's layout for python3), so that the package
# finds the data of share/sextant and `sextant run` finds the package the same way in both.
set(SEXTANT_INSTALL_PYTHONDIR lib/python3/dist-packages/sextant)
set(SEXTANT_PYTHON_BUILD_DIR ${PROJECT_BINARY_DIR}/${SEXTANT_INSTALL_PYTHONDIR})

# Debian's interpreter, which carries Debian's numpy and pytest (a python3 of the user's own on
# PATH may have neither); else the first python3 found.
if(NOT PYTHON_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(PYTHON_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python of the sextant module")
endif()
find_package(pybind11 2.6 CONFIG REQUIRED)
set(SEXTANT_PYTHON ${PYTHON_EXECUTABLE} PARENT_SCOPE)

file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
if(NOT SEXTANT_BUILD_DDS)
  list(FILTER sources EXCLUDE REGEX "bind_(agent|plan)\\.cpp$")
endif()
pybind11_add_module(_sextant MODULE NO_EXTRAS ${sources})
sextant_warnings(_sextant)
target_link_libraries(_sextant PRIVATE sextant::core sextant::app spdlog::spdlog)
if(SEXTANT_BUILD_DDS)
  target_link_libraries(_sextant PRIVATE sextant::agent sextant::plan)
  target_compile_definitions(_sextant PRIVATE SEXTANT_HAVE_DDS=1)
endif()
set_target_properties(_sextant PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${SEXTANT_PYTHON_BUILD_DIR})
# Found beside the programs' data: sextant run's children and the package's own data lookups.
add_dependencies(_sextant sextant_data)

file(GLOB package CONFIGURE_DEPENDS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}
  ${CMAKE_CURRENT_SOURCE_DIR}/sextant/*.py)
set(outputs)
foreach(file IN LISTS package)
  add_custom_command(OUTPUT ${PROJECT_BINARY_DIR}/lib/python3/dist-packages/${file}
    COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CMAKE_CURRENT_SOURCE_DIR}/${file}
      ${PROJECT_BINARY_DIR}/lib/python3/dist-packages/${file}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${file})
  list(APPEND outputs ${PROJECT_BINARY_DIR}/lib/python3/dist-packages/${file})
endforeach()
add_custom_target(sextant_python ALL DEPENDS ${outputs} _sextant)

install(TARGETS _sextant LIBRARY DESTINATION ${SEXTANT_INSTALL_PYTHONDIR} COMPONENT runtime)
install(DIRECTORY sextant/ DESTINATION ${SEXTANT_INSTALL_PYTHONDIR} COMPONENT runtime
  FILES_MATCHING PATTERN "*.py")
