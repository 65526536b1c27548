# Google Benchmark programs: built by default, not run by CI. Run e.g.
#   build/bin/sim_bench --benchmark_format=json
find_package(benchmark REQUIRED)
add_executable(sim_bench sim_bench.cc)
target_link_libraries(sim_bench PRIVATE gtos_control gtos_sim gtos_track gtos_core gtos_test_support benchmark::benchmark)
add_executable(game_bench game_bench.cc)
target_link_libraries(game_bench PRIVATE gtos_game gtos_core benchmark::benchmark)
add_executable(opt_bench opt_bench.cc)
target_link_libraries(opt_bench PRIVATE gtos_opt gtos_core benchmark::benchmark)
