# Google Benchmark programs; numbers go into docs/performance.md with the command used.
add_executable(sim_bench sim_bench.cpp)
sextant_warnings(sim_bench)
target_link_libraries(sim_bench PRIVATE sextant::core benchmark::benchmark)

# Rigidity analysis at scale (docs/performance.md, "Rigidity analysis").
add_executable(analyze_bench analyze_bench.cpp)
sextant_warnings(analyze_bench)
target_link_libraries(analyze_bench PRIVATE sextant::core benchmark::benchmark)
target_include_directories(analyze_bench PRIVATE ${PROJECT_SOURCE_DIR}/common/rigidity/src)  # sparse_rank.h

# Distributed runtime (docs/performance.md, "Distributed runtime"), one family a file in dds/:
# the bare Fast DDS floors, `sextant run` in lockstep against them, `run --secure` against plain.
if(SEXTANT_BUILD_DDS AND TARGET sextant::dds)
  add_executable(dds_bench dds/main.cpp dds/floors.cpp dds/runs.cpp dds/raw_bench.cpp
    dds/lockstep_bench.cpp dds/secure_bench.cpp)
  sextant_warnings(dds_bench)
  target_link_libraries(dds_bench PRIVATE sextant::dds benchmark::benchmark
    nlohmann_json::nlohmann_json)
  target_compile_definitions(dds_bench PRIVATE SEXTANT_CLI="$<TARGET_FILE:sextant>")
  add_dependencies(dds_bench sextant sextant-world sextant-agent)
endif()
