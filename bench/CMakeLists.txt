# Google Benchmark programs; numbers go into docs/performance.md with the command used.
add_executable(sim_bench sim_bench.cpp)
sextant_warnings(sim_bench)
target_link_libraries(sim_bench PRIVATE sextant::core benchmark::benchmark)
