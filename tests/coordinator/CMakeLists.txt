find_package(SQLite3 REQUIRED)  # job_store_test edits stores as a user with sqlite3 would
# The stages' Runs (coordinator/) against known answers. Every *_test.cc of this folder is part of
# coordinator_test, so a new stage's tests need no line here (docs/stages.md#adding-a-stage).
if(TARGET gtos_coordinator_lib)
  file(GLOB stage_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
  gtos_test(coordinator_test SOURCES
    register_tasks.cc
    ${stage_tests}
    LIBS gtos_coordinator_lib gtos_rl gtos_io gtos_viz gtos_opt gtos_game opencv_core opencv_imgcodecs SQLite::SQLite3)
  target_compile_options(coordinator_test PRIVATE ${GTOS_OPT_EIGEN_WARNING_FIX})
endif()
