find_package(SQLite3 REQUIRED)  # job_store_test edits stores as a user with sqlite3 would
if(TARGET gtos_coordinator_lib)
  gtos_test(coordinator_test SOURCES
    plot_test.cc
    register_tasks.cc
    enumerate_test.cc
    job_store_test.cc
    race_stage_test.cc
    run_dir_test.cc
    single_stage_test.cc
    synthesize_test.cc
    track_name_test.cc
    LIBS gtos_coordinator_lib gtos_rl gtos_io gtos_viz gtos_opt gtos_game opencv_core opencv_imgcodecs SQLite::SQLite3)
  target_compile_options(coordinator_test PRIVATE ${GTOS_OPT_EIGEN_WARNING_FIX})
endif()
