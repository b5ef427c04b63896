# web/: the page of `sextant view` (src/) and the JavaScript it runs on, three.js and uPlot from
# npm pinned by package-lock.json (`npm ci` in web/, deploy/install-deps.sh). The page and
# those libraries' files are copied into build/share/sextant/web and installed into
# share/sextant/web: the page loads nothing from elsewhere at run time, and nothing of
# node_modules is committed.
set(SEXTANT_WEB_MODULES ${CMAKE_CURRENT_SOURCE_DIR}/node_modules)
set(vendor_files
  three/build/three.module.js:three.module.js
  three/examples/jsm/controls/OrbitControls.js:addons/controls/OrbitControls.js
  uplot/dist/uPlot.esm.js:uPlot.esm.js
  uplot/dist/uPlot.min.css:uPlot.min.css)
foreach(entry IN LISTS vendor_files)
  string(REPLACE ":" ";" pair ${entry})
  list(GET pair 0 from)
  if(NOT EXISTS ${SEXTANT_WEB_MODULES}/${from})
    message(FATAL_ERROR "web/node_modules/${from} is missing: run `npm ci` in web/ "
      "(deploy/install-deps.sh does), or configure with -DSEXTANT_BUILD_VIEW=OFF")
  endif()
endforeach()

set(web_build_dir ${PROJECT_BINARY_DIR}/share/sextant/web)
set(outputs)
file(GLOB page_files CONFIGURE_DEPENDS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}/src
  ${CMAKE_CURRENT_SOURCE_DIR}/src/*)
foreach(file IN LISTS page_files)
  add_custom_command(OUTPUT ${web_build_dir}/${file}
    COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CMAKE_CURRENT_SOURCE_DIR}/src/${file}
      ${web_build_dir}/${file}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/${file})
  list(APPEND outputs ${web_build_dir}/${file})
  install(FILES src/${file} DESTINATION ${SEXTANT_INSTALL_DATADIR}/web COMPONENT runtime)
endforeach()
foreach(entry IN LISTS vendor_files)
  string(REPLACE ":" ";" pair ${entry})
  list(GET pair 0 from)
  list(GET pair 1 to)
  add_custom_command(OUTPUT ${web_build_dir}/vendor/${to}
    COMMAND ${CMAKE_COMMAND} -E copy_if_different ${SEXTANT_WEB_MODULES}/${from}
      ${web_build_dir}/vendor/${to}
    DEPENDS ${SEXTANT_WEB_MODULES}/${from} ${CMAKE_CURRENT_SOURCE_DIR}/package-lock.json)
  list(APPEND outputs ${web_build_dir}/vendor/${to})
  get_filename_component(to_dir ${to} DIRECTORY)
  install(FILES ${SEXTANT_WEB_MODULES}/${from}
    DESTINATION ${SEXTANT_INSTALL_DATADIR}/web/vendor/${to_dir} COMPONENT runtime)
endforeach()
# The libraries' licences travel with their files.
foreach(package three uplot)
  install(FILES ${SEXTANT_WEB_MODULES}/${package}/LICENSE
    DESTINATION ${SEXTANT_INSTALL_DATADIR}/web/vendor RENAME LICENSE.${package}
    COMPONENT runtime)
endforeach()
add_custom_target(sextant_web ALL DEPENDS ${outputs})
