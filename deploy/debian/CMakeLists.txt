# The Debian packages (`cpack -G DEB` in the build tree; docs/install.md) and what a Debian
# package carries beside the programs, made at build time from the programs themselves:
#   share/man/man1/<program>.1.gz                 help2man from each program's --help (and for
#                                                 sextant every sub-command's, man_commands.py)
#   share/bash-completion/completions/sextant     `sextant completion bash`, from the CLI's own
#                                                 option tables
#   share/doc/<package>/{copyright,changelog.gz}  DEP-5 copyright and the Debian changelog
#   share/doc/sextant/README.md.gz                the project's README
# Packages: sextant (component runtime: the programs, share/sextant and the above under /usr;
# Depends by dpkg-shlibdeps, Recommends the plot stack), sextant-dev (component development:
# headers, static libraries, the CMake package; Depends by hand on the -dev packages whose
# CMake packages sextantConfig.cmake finds) and sextant-dbgsym (the programs' debug symbols,
# split off by cpack: the symbol tables in a Release build, full DWARF in RelWithDebInfo).
# The test install.deb checks lintian, the contents and that Depends and Recommends cover what
# every file in the packages needs.
option(SEXTANT_MAN_PAGES "Make the manual pages of the programs (help2man)" ON)
find_program(GZIP_EXECUTABLE gzip REQUIRED)
find_package(Python3 COMPONENTS Interpreter REQUIRED)

set(SEXTANT_PROGRAMS sextant)
if(SEXTANT_BUILD_DDS AND TARGET sextant-world)
  list(APPEND SEXTANT_PROGRAMS sextant-world sextant-agent)
endif()

set(share ${PROJECT_BINARY_DIR}/share)
set(generated)

# gzip -9n: maximal compression, no name or time stamp in the header (reproducible, as lintian
# wants).
function(sextant_gzip input output)
  add_custom_command(OUTPUT ${output}
    COMMAND sh -c "'${GZIP_EXECUTABLE}' -9nc '${input}' > '${output}'"
    DEPENDS ${input} VERBATIM)
endfunction()

# The date of the latest changelog entry: the manual pages' date (SOURCE_DATE_EPOCH, which
# help2man honours), so that the same source makes the same pages.
file(STRINGS ${CMAKE_CURRENT_SOURCE_DIR}/changelog trailers REGEX "^ -- .*>  ")
list(GET trailers 0 trailer)
string(REGEX REPLACE "^ -- .*>  " "" changelog_date "${trailer}")
execute_process(COMMAND date -u -d "${changelog_date}" +%s OUTPUT_VARIABLE changelog_epoch
  OUTPUT_STRIP_TRAILING_WHITESPACE COMMAND_ERROR_IS_FATAL ANY)

if(SEXTANT_MAN_PAGES)
  find_program(HELP2MAN_EXECUTABLE help2man REQUIRED)
  set(summary_sextant "bearing-only formation control: rigidity analysis and distributed runs")
  set(summary_sextant-world "the simulated world process of a distributed Sextant run")
  set(summary_sextant-agent "one formation agent process of a distributed Sextant run")
  file(MAKE_DIRECTORY ${share}/man/man1)
  foreach(program IN LISTS SEXTANT_PROGRAMS)
    set(page ${share}/man/man1/${program}.1)
    set(include ${CMAKE_CURRENT_SOURCE_DIR}/${program}.h2m)
    set(make_include)
    if(program STREQUAL "sextant")
      # The static sections, then every sub-command's --help.
      set(include ${CMAKE_CURRENT_BINARY_DIR}/sextant.h2m)
      set(make_include COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/man_commands.py
        $<TARGET_FILE:sextant> ${CMAKE_CURRENT_SOURCE_DIR}/sextant.h2m ${include})
    endif()
    add_custom_command(OUTPUT ${page}
      ${make_include}
      COMMAND ${CMAKE_COMMAND} -E env SEXTANT_DATA_DIR= SOURCE_DATE_EPOCH=${changelog_epoch}
        ${HELP2MAN_EXECUTABLE} --no-info --no-discard-stderr --section=1
        "--name=${summary_${program}}" --include=${include} --output=${page}
        $<TARGET_FILE:${program}>
      DEPENDS ${program} ${CMAKE_CURRENT_SOURCE_DIR}/${program}.h2m
        ${CMAKE_CURRENT_SOURCE_DIR}/man_commands.py
      COMMENT "help2man ${program}" VERBATIM)
    sextant_gzip(${page} ${page}.gz)
    list(APPEND generated ${page}.gz)
  endforeach()
  install(DIRECTORY ${share}/man/man1 DESTINATION share/man COMPONENT runtime
    FILES_MATCHING PATTERN "*.1.gz")
endif()

set(completion ${share}/bash-completion/completions/sextant)
file(MAKE_DIRECTORY ${share}/bash-completion/completions)
add_custom_command(OUTPUT ${completion}
  COMMAND sh -c "'$<TARGET_FILE:sextant>' completion bash > '${completion}'"
  DEPENDS sextant COMMENT "sextant completion bash" VERBATIM)
list(APPEND generated ${completion})
install(FILES ${completion} DESTINATION share/bash-completion/completions COMPONENT runtime)

# share/doc: each package its own copyright and changelog (lintian), sextant the README too.
set(doc ${CMAKE_CURRENT_BINARY_DIR}/doc)
file(MAKE_DIRECTORY ${doc})
sextant_gzip(${CMAKE_CURRENT_SOURCE_DIR}/changelog ${doc}/changelog.gz)
sextant_gzip(${PROJECT_SOURCE_DIR}/README.md ${doc}/README.md.gz)
list(APPEND generated ${doc}/changelog.gz ${doc}/README.md.gz)
set(components runtime development)
set(packages sextant sextant-dev)
foreach(component package IN ZIP_LISTS components packages)
  install(FILES ${CMAKE_CURRENT_SOURCE_DIR}/copyright ${doc}/changelog.gz
    DESTINATION share/doc/${package} COMPONENT ${component})
endforeach()
install(FILES ${doc}/README.md.gz DESTINATION share/doc/sextant COMPONENT runtime)
add_custom_target(sextant_package_files ALL DEPENDS ${generated})

# --- cpack -G DEB ---------------------------------------------------------------------------
set(CPACK_PACKAGE_NAME sextant)
set(CPACK_PACKAGE_VENDOR "The Sextant project")
set(CPACK_PACKAGE_CONTACT
  "Sextant maintainers <sextant-maintainers@lists.sextant-project.org>")
set(CPACK_PACKAGE_HOMEPAGE_URL "https://www.sextant-project.org")
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_COMPONENTS_ALL runtime development)
set(CPACK_DEB_COMPONENT_INSTALL ON)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
# The programs' debug symbols in sextant-dbgsym_<version>_<arch>.ddeb (/usr/lib/debug/
# .build-id/, as Debian's -dbgsym packages), the programs stripped.
set(CPACK_DEBIAN_RUNTIME_DEBUGINFO_PACKAGE ON)
# Files and directories as root owns them, whoever runs cpack.
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)

set(CPACK_DEBIAN_RUNTIME_PACKAGE_NAME sextant)
# The pictures (plot scripts: matplotlib, numpy; yaml for the sensing graph of a run) and the
# credentials of `run --secure` (openssl); sextant works without them, so Recommends.
set(CPACK_DEBIAN_RUNTIME_PACKAGE_RECOMMENDS
  "python3, python3-matplotlib, python3-numpy, python3-yaml, openssl")
set(CPACK_DEBIAN_RUNTIME_DESCRIPTION
"bearing-only formation control: rigidity toolkit and DDS runtime
Sextant implements bearing-only formation control after Zhao and Zelazo
(IEEE TAC 2016): the bearing rigidity test, the target formation, and the
control laws (8) with a common frame and (19) without one, with rigid
components and rigidity enforcement after Tron, Carlone, Dellaert and
Daniilidis.

`sextant analyze` reports the rigidity of a formation file, `sextant sim`
runs a scenario in process, and `sextant run` runs it distributed: one
Fast DDS process per agent and a simulated world process that injects
noise, delays, losses and crashes, optionally under DDS-Security. Every
run writes its trajectory, events and summary, and a picture of it.")

set(CPACK_DEBIAN_DEVELOPMENT_PACKAGE_NAME sextant-dev)
set(CPACK_DEBIAN_DEVELOPMENT_PACKAGE_SECTION libdevel)
set(CPACK_DEBIAN_DEVELOPMENT_DESCRIPTION
"bearing-only formation control: libraries and headers
Sextant implements bearing-only formation control after Zhao and Zelazo
(IEEE TAC 2016) with one Fast DDS process per agent.

This package holds the static libraries, the headers and the CMake package
(find_package(sextant): sextant::core, sextant::dds, sextant::agent) to
build agent programs with a control law of one's own, run as every agent
of `sextant run --agent-program`.")
set(SEXTANT_DEV_DEPENDS "sextant (= ${PROJECT_VERSION})" "libeigen3-dev (>= 3.4)"
  libspdlog-dev libfmt-dev libyaml-cpp-dev libcli11-dev nlohmann-json3-dev libsuitesparse-dev)
if(SEXTANT_BUILD_DDS)
  list(APPEND SEXTANT_DEV_DEPENDS libfastrtps-dev libfastcdr-dev)
endif()
list(JOIN SEXTANT_DEV_DEPENDS ", " CPACK_DEBIAN_DEVELOPMENT_PACKAGE_DEPENDS)
include(CPack)
