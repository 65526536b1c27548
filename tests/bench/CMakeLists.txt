# Google Benchmark programs: built by default, not run by CI. Run e.g.
#   build/bin/sim_bench --benchmark_format=json
find_package(benchmark REQUIRED)

# A benchmark is built when every library it needs is part of this build (GTOS_SKIP_AREAS).
function(gtos_bench name)
  foreach(lib ${ARGN})
    if(NOT TARGET ${lib})
      return()
    endif()
  endforeach()
  add_executable(${name} ${name}.cc)
  target_link_libraries(${name} PRIVATE ${ARGN} gtos_test_support benchmark::benchmark)
endfunction()

gtos_bench(sim_bench gtos_control gtos_sim gtos_track gtos_core)
gtos_bench(planner_bench gtos_planner gtos_control gtos_core)
gtos_bench(game_bench gtos_game gtos_core)
gtos_bench(opt_bench gtos_opt gtos_core)
gtos_bench(raceline_bench gtos_raceline gtos_track gtos_core)
gtos_bench(enumerate_bench gtos_objective gtos_planner gtos_game gtos_opt gtos_core)
gtos_bench(nn_bench gtos_nn gtos_core)
if(TARGET nn_bench)
  target_compile_options(nn_bench PRIVATE ${GTOS_OPT_EIGEN_WARNING_FIX})  # see common/opt
endif()
gtos_bench(rl_bench gtos_rl gtos_core)
if(TARGET rl_bench)
  target_compile_options(rl_bench PRIVATE ${GTOS_OPT_EIGEN_WARNING_FIX})
endif()
