# gtos-coordinator: stage planning and aggregation (the stage table), the DDS executor and the
# SQLite job store; see README.md. gtos_coordinator_lib holds the testable parts; the executable
# is a thin CLI over it. Every stage's common part and task kinds are in common/ (common/stages/,
# common/tasks/).
find_package(SQLite3 REQUIRED)
add_library(gtos_coordinator_lib STATIC
  dds_executor.cc
  job_store.cc
  run_dir.cc
  stages.cc
)
target_link_libraries(gtos_coordinator_lib
  PUBLIC gtos_tasks_all gtos_jobs gtos_config gtos_dds gtos_opt gtos_game gtos_core Threads::Threads SQLite::SQLite3
  PRIVATE gtos_io gtos_viz gtos_stats gtos_report gtos_replay_figure gtos_space nlohmann_json::nlohmann_json gtos_options)
target_compile_options(gtos_coordinator_lib PRIVATE ${GTOS_OPT_EIGEN_WARNING_FIX})

# Each stage's Run (coordinator/stage.h: GTOS_STAGE_RUN), one line per stage (cmake/GtosStage.cmake).
gtos_stage_run(synthesize synthesize.cc)
gtos_stage_run(enumerate enumerate.cc)
gtos_stage_run(train train_stage.cc)
gtos_stage_run(race race_stage.cc)
gtos_stage_run(single single_stage.cc)

add_executable(gtos-coordinator main.cc)
target_link_libraries(gtos-coordinator PRIVATE gtos_coordinator_lib gtos_io CLI11::CLI11 nlohmann_json::nlohmann_json gtos_options)
