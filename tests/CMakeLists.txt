# Unit tests mirror the concept folders of common/: common/<concept>/src/<module>.cpp is tested
# by tests/unit/<concept>/<module>_test.cpp, one program each, registered by sextant_test
# (cmake/SextantHelpers.cmake). A test may reach its folder's internal headers (src/).
# The libraries of coordinator/ (launcher, world) and agent/ are tested the same way, from
# tests/unit/<library>/, without a DDS participant.
set(SEXTANT_TEST_FOLDERS base geometry record rigidity model formats generate app)
set(SEXTANT_TEST_SRC_base ${PROJECT_SOURCE_DIR}/common/base/src)
if(SEXTANT_BUILD_DDS AND TARGET sextant::dds)
  list(APPEND SEXTANT_TEST_FOLDERS dds launcher world agent plan)
endif()
foreach(concept IN LISTS SEXTANT_TEST_FOLDERS)
  if(concept STREQUAL "launcher" OR concept STREQUAL "world" OR concept STREQUAL "plan")
    set(src_dir ${PROJECT_SOURCE_DIR}/coordinator/${concept}/src)
    set(libs sextant::${concept})
  elseif(concept STREQUAL "dds")
    set(src_dir ${PROJECT_SOURCE_DIR}/common/dds/src)
    set(libs sextant::dds)
  elseif(concept STREQUAL "agent")
    set(src_dir ${PROJECT_SOURCE_DIR}/agent/src)
    set(libs sextant::agent sextant::dds spdlog::spdlog)
  else()
    set(src_dir ${PROJECT_SOURCE_DIR}/common/${concept}/src)
    set(libs sextant::core sextant::app)
  endif()
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/${concept}/*_test.cpp)
  foreach(source ${sources})
    get_filename_component(name ${source} NAME_WE)
    sextant_test(${name} SOURCES ${source} LIBS ${libs} LABELS unit)
    target_include_directories(${name} PRIVATE ${src_dir})
  endforeach()
endforeach()

# The agent SDK's public headers include no DDS header (a law program compiles against Sextant
# alone): the compiler lists what they read with the include directories users get.
if(SEXTANT_BUILD_DDS AND TARGET sextant::agent)
  find_package(Python3 COMPONENTS Interpreter REQUIRED)
  add_test(NAME agent.sdk_headers
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/unit/agent/sdk_headers_test.py
      --compiler ${CMAKE_CXX_COMPILER}
      "--include-dirs=$<TARGET_PROPERTY:sextant_agent,INTERFACE_INCLUDE_DIRECTORIES>")
  set_tests_properties(agent.sdk_headers PROPERTIES LABELS unit)
endif()

# The project's files cite only the repository's own files (no design or style file beside the
# checkout; every docs/*.md named exists).
find_package(Python3 COMPONENTS Interpreter REQUIRED)
add_test(NAME docs.citations
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/unit/docs_citations_test.py
    ${PROJECT_SOURCE_DIR})
set_tests_properties(docs.citations PROPERTIES LABELS unit)

# Tests that run the `sextant` binary (bad input, outputs contract, gallery).
file(GLOB SEXTANT_CLI_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*_test.cpp)
foreach(source ${SEXTANT_CLI_TESTS})
  get_filename_component(name ${source} NAME_WE)
  sextant_test(${name} SOURCES ${source} LIBS sextant::core nlohmann_json::nlohmann_json
    LABELS cli)
  add_dependencies(${name} sextant)
  target_compile_definitions(${name} PRIVATE SEXTANT_CLI="$<TARGET_FILE:sextant>")
  if(SEXTANT_BUILD_DDS AND TARGET sextant::dds)
    target_compile_definitions(${name} PRIVATE SEXTANT_HAVE_DDS=1)
  endif()
endforeach()

# Distributed runtime (issue 4): multi-process loopback tests, each case on its own DDS domain
# (mcap.* below: 80-82), all below 102: domain d's RTPS ports start at 7400 + 250 d, and from 102 up they lie in Linux's
# ephemeral port range (32768-60999), where another socket can take a fixed port first
# (41-52; 40 is dds_samples_test's, 39 multihost's) so that they run in parallel with ctest -j2; plus the
# sample conversion/rejection test with an in-process agent node.
if(SEXTANT_BUILD_DDS AND TARGET sextant::dds)
  find_package(Python3 COMPONENTS Interpreter REQUIRED)
  set(SEXTANT_DDS_CASES lockstep_equals_sim realtime_converges frame_rotation sigint_cleanup
    agent_crash_cleanup lockstep_lost_samples lockstep_faults_equal_sim realtime_faults
    campaign_distributed realtime_process_kill foreign_participant lockstep_discovery_server)
  # A test-only agent program on the agent library (lockstep_lost_samples).
  add_executable(sextant-agent-lossy support/lossy_agent.cpp)
  sextant_warnings(sextant-agent-lossy)
  target_link_libraries(sextant-agent-lossy PRIVATE sextant::agent)
  # A test-only participant writing samples in a run's name (foreign_participant).
  add_executable(sextant-test-intruder support/intruder.cpp)
  sextant_warnings(sextant-test-intruder)
  target_link_libraries(sextant-test-intruder PRIVATE sextant::dds)
  set(domain 41)
  foreach(case IN LISTS SEXTANT_DDS_CASES)
    add_test(NAME dds_runtime.${case}
      COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/integration/dds_runtime_test.py
        ${case} --sextant $<TARGET_FILE:sextant> --source-dir ${PROJECT_SOURCE_DIR}
        --lossy-agent $<TARGET_FILE:sextant-agent-lossy>
        --intruder $<TARGET_FILE:sextant-test-intruder>
        --domain ${domain} --work ${CMAKE_CURRENT_BINARY_DIR}/dds_runtime)
    set_tests_properties(dds_runtime.${case} PROPERTIES LABELS "integration;dds" TIMEOUT 180)
    math(EXPR domain "${domain} + 1")
  endforeach()
  # Two "hosts" on one machine: the world and the agents in two network namespaces joined by a
  # veth pair, UDPv4 only (needs root / CAP_NET_ADMIN and `ip`; exit 77 = skipped otherwise).
  add_test(NAME dds_runtime.multihost
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/integration/multihost_test.py
      --sextant $<TARGET_FILE:sextant> --source-dir ${PROJECT_SOURCE_DIR}
      --domain 39 --work ${CMAKE_CURRENT_BINARY_DIR}/dds_runtime)
  set_tests_properties(dds_runtime.multihost PROPERTIES LABELS "dds;integration"
    SKIP_RETURN_CODE 77 TIMEOUT 120)
  # Four "hosts" on a bridge: the world (the run's discovery server) on one, the agents spread
  # over the other three as its clients, on a topic per agent (issue 9); domain 54.
  add_test(NAME dds_runtime.multihost_discovery_server
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/integration/multihost_test.py
      --sextant $<TARGET_FILE:sextant> --source-dir ${PROJECT_SOURCE_DIR} --hosts 4
      --discovery server --domain 54 --work ${CMAKE_CURRENT_BINARY_DIR}/dds_runtime_hosts4)
  set_tests_properties(dds_runtime.multihost_discovery_server PROPERTIES
    LABELS "dds;integration" SKIP_RETURN_CODE 77 TIMEOUT 120)
  # Faults on the wire between those two hosts (issue 10, docs/reliability.md): loss by
  # nftables on the agents' host, and partitions of it (link down, then up), in realtime;
  # domains 64 (loss) and 65 (partition). Skipped (77) where namespaces cannot be made.
  set(domain 64)
  foreach(case loss partition)
    add_test(NAME wire_faults.${case}
      COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/integration/wire_faults_test.py
        ${case} --sextant $<TARGET_FILE:sextant> --source-dir ${PROJECT_SOURCE_DIR}
        --domain ${domain} --work ${CMAKE_CURRENT_BINARY_DIR}/wire_faults)
    set_tests_properties(wire_faults.${case} PROPERTIES LABELS "dds;integration"
      SKIP_RETURN_CODE 77 TIMEOUT 120)
    math(EXPR domain "${domain} + 1")
  endforeach()
  # The same two hosts under DDS-Security (docs/reliability.md): loss, then a partition longer
  # than the participant lease (the agents authenticate again); domain 73.
  add_test(NAME wire_faults.secure
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/integration/wire_faults_test.py
      secure --sextant $<TARGET_FILE:sextant> --source-dir ${PROJECT_SOURCE_DIR}
      --domain 73 --work ${CMAKE_CURRENT_BINARY_DIR}/wire_faults)
  set_tests_properties(wire_faults.secure PROPERTIES LABELS "dds;integration;security"
    SKIP_RETURN_CODE 77 TIMEOUT 150)
  # The hosts themselves (deploy/netns/hosts.py): three on a bridge, UDP between all of
  # them, loss and a partition of one; no DDS.
  add_test(NAME netns.hosts
    COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/deploy/netns/hosts.py selftest)
  set_tests_properties(netns.hosts PROPERTIES LABELS "integration" SKIP_RETURN_CODE 77
    TIMEOUT 60)
  # DDS-Security (docs/security.md): secure runs, intruders without or with the wrong
  # credentials, bad credential sets. Domains 66-69 and 71, 72; exit 77 (skipped) without
  # the security plugins or openssl.
  set(domain 66)
  foreach(case lockstep_equals_sim realtime_converges unauthenticated_intruder permissions
      bad_credentials keep_credentials)
    add_test(NAME security.${case}
      COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/integration/security_test.py
        ${case} --sextant $<TARGET_FILE:sextant> --source-dir ${PROJECT_SOURCE_DIR}
        --intruder $<TARGET_FILE:sextant-test-intruder>
        --domain ${domain} --work ${CMAKE_CURRENT_BINARY_DIR}/security)
    set_tests_properties(security.${case} PROPERTIES LABELS "dds;integration;security"
      SKIP_RETURN_CODE 77 TIMEOUT 180)
    math(EXPR domain "${domain} + 1")
    if(domain EQUAL 70)
      set(domain 71)
    endif()
  endforeach()
  # Its cases share domain 40: one at a time (two worlds on one domain confuse each other).
  sextant_test(dds_samples_test SOURCES integration/dds_samples_test.cpp
    LIBS sextant::agent sextant::dds LABELS dds RESOURCE_LOCK sextant_domain_40)
  target_include_directories(dds_samples_test PRIVATE ${PROJECT_SOURCE_DIR}/agent/src)

  # `run --agent-program` with programs that cannot serve: a bad path (exit 2), one that exits
  # at once, one that never becomes ready (exit 1, naming them). Domain 63.
  add_test(NAME agent_program.errors
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/integration/agent_program_test.py
      --sextant $<TARGET_FILE:sextant> --source-dir ${PROJECT_SOURCE_DIR} --domain 63
      --work ${CMAKE_CURRENT_BINARY_DIR}/agent_program)
  set_tests_properties(agent_program.errors PROPERTIES LABELS "integration;dds" TIMEOUT 180)

  # The installed and packaged Sextant (issue 11, docs/install.md): install.relocatable,
  # install.custom_law (examples/custom_law against an installed prefix), install.deb; domains
  # 60-62. They install the whole build tree (cmake --install, cpack), which writes the build
  # tree's install manifest: one at a time. relocatable exits 77 (skipped) where a mount
  # namespace cannot hide the source and build trees.
  # install.python: `import sextant` and a Python law from a moved prefix; domain 89.
  set(domain 60)
  foreach(case relocatable custom_law deb python)
    add_test(NAME install.${case}
      COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/install/install_test.py ${case}
        --source-dir ${PROJECT_SOURCE_DIR} --build-dir ${PROJECT_BINARY_DIR}
        --cmake ${CMAKE_COMMAND} --cpack ${CMAKE_CPACK_COMMAND} --domain ${domain})
    set_tests_properties(install.${case} PROPERTIES LABELS "install" TIMEOUT 600
      RESOURCE_LOCK sextant_install SKIP_RETURN_CODE 77)
    math(EXPR domain "${domain} + 1")
    if(domain EQUAL 63)
      set(domain 89)
    endif()
  endforeach()
endif()

# The Python module (docs/python.md): pytest with Debian's python3 (numpy, python3-pytest), the
# package from the build tree. python.agent_law runs distributed runs with laws written in
# Python (domain 88, under the DDS tests' lock).
if(SEXTANT_BUILD_PYTHON AND TARGET _sextant)
  set(python_env
    "PYTHONPATH=${PROJECT_BINARY_DIR}/lib/python3/dist-packages"
    "SEXTANT_CLI=$<TARGET_FILE:sextant>" "SEXTANT_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
    "PYTHONDONTWRITEBYTECODE=1")
  set(python_cases analysis simulate bad_input interrupt)
  if(SEXTANT_BUILD_DDS)
    list(APPEND python_cases plan python_law)
  endif()
  foreach(case IN LISTS python_cases)
    set(name python.${case})
    if(case STREQUAL "python_law")
      set(name python.agent_law)
    endif()
    add_test(NAME ${name}
      COMMAND ${SEXTANT_PYTHON} -m pytest -q -p no:cacheprovider -rs
        ${CMAKE_CURRENT_SOURCE_DIR}/python/test_${case}.py
        --basetemp=${CMAKE_CURRENT_BINARY_DIR}/python-${case})
    set_tests_properties(${name} PROPERTIES ENVIRONMENT "${python_env}" LABELS python
      TIMEOUT 300)
  endforeach()
  set_tests_properties(python.agent_law PROPERTIES LABELS "python;integration;dds"
    ENVIRONMENT "${python_env};SEXTANT_TEST_DOMAIN=88" TIMEOUT 600)
endif()

# run.mcap read by an independent reader (issue 16, docs/recording.md): tests/mcap/mcap_test.py
# runs `sextant` and hands the files to tests/mcap/check_run.js, the MCAP project's own reader
# (@mcap/core) with Foxglove's published schemas, installed by `npm ci --prefix tests/mcap`
# (deploy/install-deps.sh). Without DDS: label cli; with `sextant run`: integration;dds on
# domains 80 (run_lockstep), 81 (run_killed_world) and 82 (bad_out, which must start nothing).
find_package(Python3 COMPONENTS Interpreter REQUIRED)
find_program(SEXTANT_NODE node)
if(NOT SEXTANT_NODE)
  set(SEXTANT_NODE node)  # the tests say that Node.js is missing
endif()
set(SEXTANT_MCAP_CASES sim no_mcap campaign plot bad_out)
if(SEXTANT_BUILD_DDS AND TARGET sextant::dds)
  list(APPEND SEXTANT_MCAP_CASES run_lockstep run_killed_world)
endif()
foreach(case IN LISTS SEXTANT_MCAP_CASES)
  set(domain_args)
  set(labels cli)
  if(SEXTANT_BUILD_DDS AND TARGET sextant::dds)
    if(case STREQUAL "run_lockstep")
      set(domain_args --domain 80)
      set(labels "integration;dds")
    elseif(case STREQUAL "run_killed_world")
      set(domain_args --domain 81)
      set(labels "integration;dds")
    elseif(case STREQUAL "bad_out")
      set(domain_args --domain 82)
    endif()
  endif()
  add_test(NAME mcap.${case}
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/mcap/mcap_test.py ${case}
      --sextant $<TARGET_FILE:sextant> --source-dir ${PROJECT_SOURCE_DIR} ${domain_args}
      --node ${SEXTANT_NODE} --work ${CMAKE_CURRENT_BINARY_DIR}/mcap)
  set_tests_properties(mcap.${case} PROPERTIES LABELS "${labels}" TIMEOUT 300)
endforeach()

# `sextant bench` is tested against a real benchmark program.
if(SEXTANT_BUILD_BENCHMARKS AND TARGET tools_cli_test)
  add_dependencies(tools_cli_test sim_bench)
  target_compile_definitions(tools_cli_test PRIVATE SEXTANT_HAVE_BENCHMARKS=1)
endif()

# libFuzzer targets (SEXTANT_FUZZ, clang): the file parsers and the validation of every DDS
# sample type, each run for a short while by ctest (label fuzz) from a seed corpus.
if(SEXTANT_FUZZ)
  add_subdirectory(fuzz)
endif()

# `sextant view` (issue 17, docs/view.md). Unit: the Foxglove protocol's messages, the replay's
# reading of run.mcap. CLI: bad input (view_cli_test, label cli). Label view: the Foxglove
# project's own client (@foxglove/ws-protocol) and headless Chromium (Debian's chromium,
# playwright-core) against `sextant view` of a recorded run, and of live runs on domains 90
# (ws_live), 91 (page_live) and 92 (ws_live_secure), which no other test uses.
if(SEXTANT_BUILD_VIEW)
  foreach(name foxglove_protocol_test recorded_channels_test)
    sextant_test(${name} SOURCES unit/view/${name}.cpp LIBS sextant::view LABELS unit)
  endforeach()
  if(TARGET view_cli_test)
    target_compile_definitions(view_cli_test PRIVATE SEXTANT_HAVE_VIEW_TESTS=1)
  endif()
  find_program(SEXTANT_NODE node)
  set(web_dir ${PROJECT_SOURCE_DIR}/web)
  set(view_work ${CMAKE_CURRENT_BINARY_DIR}/view)
  set(view_scenario ${PROJECT_SOURCE_DIR}/deploy/scenarios/fig12_frameless_3d.yaml)
  add_test(NAME view.recorded_run
    COMMAND $<TARGET_FILE:sextant> sim ${view_scenario} --out ${view_work}/fig12 --quiet --no-plot)
  set_tests_properties(view.recorded_run PROPERTIES FIXTURES_SETUP view_run LABELS view)
  add_test(NAME view.ws_replay
    COMMAND ${SEXTANT_NODE} ${web_dir}/test/ws_client_test.mjs --sextant $<TARGET_FILE:sextant>
      --replay ${view_work}/fig12)
  add_test(NAME view.page_replay
    COMMAND ${SEXTANT_NODE} ${web_dir}/test/page_test.mjs --sextant $<TARGET_FILE:sextant>
      --replay ${view_work}/fig12 --screenshots ${view_work}/screenshots)
  set_tests_properties(view.ws_replay view.page_replay PROPERTIES FIXTURES_REQUIRED view_run
    LABELS view TIMEOUT 120)
  if(SEXTANT_BUILD_DDS AND TARGET sextant::dds)
    set(view_scenario ${CMAKE_CURRENT_SOURCE_DIR}/data/view/live_cube.yaml)  # 12 s realtime
    add_test(NAME view.ws_live
      COMMAND ${SEXTANT_NODE} ${web_dir}/test/ws_client_test.mjs --sextant $<TARGET_FILE:sextant>
        --live ${view_scenario} --run-dir ${view_work}/live --domain 90)
    add_test(NAME view.page_live
      COMMAND ${SEXTANT_NODE} ${web_dir}/test/page_test.mjs --sextant $<TARGET_FILE:sextant>
        --live ${view_scenario} --run-dir ${view_work}/page_live --domain 91
        --screenshots ${view_work}/screenshots)
    add_test(NAME view.ws_live_secure
      COMMAND ${SEXTANT_NODE} ${web_dir}/test/ws_client_test.mjs --sextant $<TARGET_FILE:sextant>
        --live ${view_scenario} --run-dir ${view_work}/live_secure --domain 92 --secure 1)
    set_tests_properties(view.ws_live view.page_live view.ws_live_secure PROPERTIES
      LABELS "view;dds;integration" TIMEOUT 180)
  endif()
endif()
