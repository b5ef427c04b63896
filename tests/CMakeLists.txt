# Unit tests mirror the concept folders of common/: common/<concept>/src/<module>.cpp is tested
# by tests/unit/<concept>/<module>_test.cpp, one program each, registered by sextant_test
# (cmake/SextantHelpers.cmake). A test may reach its folder's internal headers (src/).
# The libraries of coordinator/ (launcher, world) and agent/ are tested the same way, from
# tests/unit/<library>/, without a DDS participant.
set(SEXTANT_TEST_FOLDERS base geometry rigidity model formats generate app)
set(SEXTANT_TEST_SRC_base ${PROJECT_SOURCE_DIR}/common/base/src)
if(SEXTANT_BUILD_DDS AND TARGET sextant::dds)
  list(APPEND SEXTANT_TEST_FOLDERS dds launcher world agent)
endif()
foreach(concept IN LISTS SEXTANT_TEST_FOLDERS)
  if(concept STREQUAL "launcher" OR concept STREQUAL "world")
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

# Distributed runtime (issue 4): multi-process loopback tests, each case on its own DDS domain,
# all below 102: domain d's RTPS ports start at 7400 + 250 d, and from 102 up they lie in Linux's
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
  sextant_test(dds_samples_test SOURCES integration/dds_samples_test.cpp
    LIBS sextant::agent sextant::dds LABELS dds)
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
  set(domain 60)
  foreach(case relocatable custom_law deb)
    add_test(NAME install.${case}
      COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/install/install_test.py ${case}
        --source-dir ${PROJECT_SOURCE_DIR} --build-dir ${PROJECT_BINARY_DIR}
        --cmake ${CMAKE_COMMAND} --cpack ${CMAKE_CPACK_COMMAND} --domain ${domain})
    set_tests_properties(install.${case} PROPERTIES LABELS "install" TIMEOUT 600
      RESOURCE_LOCK sextant_install SKIP_RETURN_CODE 77)
    math(EXPR domain "${domain} + 1")
  endforeach()
endif()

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
