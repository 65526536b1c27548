# gtos-trainer (regret MLP, issue 7): see README.md. gtos_trainer_lib holds the testable parts
# (config, dataset reader, metrics, the run); the executable is a thin CLI over it.
if(NOT (TARGET gtos_nn AND TARGET gtos_io AND TARGET gtos_viz))
  message(STATUS "gtos-trainer: not built (needs the nn, io and viz areas)")
  return()
endif()
add_library(gtos_trainer_lib STATIC
  config.cc
  metrics.cc
  regret_data.cc
  run.cc
)
target_include_directories(gtos_trainer_lib PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(gtos_trainer_lib
  PUBLIC gtos_nn gtos_io gtos_core nlohmann_json::nlohmann_json
  PRIVATE gtos_viz yaml-cpp gtos_options)
target_compile_options(gtos_trainer_lib PRIVATE ${GTOS_OPT_EIGEN_WARNING_FIX})

# --watch (the DDS role) runs the worker loop: worker/ defines gtos_worker_lib.
add_executable(gtos-trainer main.cc watch.cc)
target_link_libraries(gtos-trainer PRIVATE gtos_trainer_lib gtos_worker_lib CLI11::CLI11 gtos_options)

# `gtos-trainer ppo` / `ppo-eval` (issue 15), when the rl area is built.
if(TARGET gtos_rl)
  target_sources(gtos-trainer PRIVATE ppo_command.cc)
  target_compile_definitions(gtos-trainer PRIVATE GTOS_HAVE_RL=1)
  target_link_libraries(gtos-trainer PRIVATE gtos_rl gtos_viz)
  target_compile_options(gtos-trainer PRIVATE ${GTOS_OPT_EIGEN_WARNING_FIX})
endif()
