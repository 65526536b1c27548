# The same bytes on any host (issue 18): a tiny pipeline run in process, its outputs' SHA-256s
# against tests/data/pipeline_hashes.txt (pipeline_hashes.sh). The run is a fixture: the
# hostile-input tests (tests/hostile) damage copies of it.
if(TARGET gtos-coordinator AND TARGET gtos)
  set(GTOS_TINY_RUN ${CMAKE_BINARY_DIR}/tests/tiny_run CACHE INTERNAL "the tiny pipeline run of the golden test")
  add_test(NAME golden.tiny_run
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/pipeline_hashes.sh run $<TARGET_FILE_DIR:gtos-coordinator> ${GTOS_DEPLOY_DIR}
      ${GTOS_TINY_RUN})
  set_tests_properties(golden.tiny_run PROPERTIES FIXTURES_SETUP tiny_run TIMEOUT 600 LABELS "golden"
    ENVIRONMENT "GTOS_CACHE_DIR=${CMAKE_BINARY_DIR}/test-cache")
  add_test(NAME golden.pipeline_hashes
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/pipeline_hashes.sh check ${GTOS_TINY_RUN} ${GTOS_TEST_DATA}/pipeline_hashes.txt
      $<TARGET_FILE_DIR:gtos>)
  set_tests_properties(golden.pipeline_hashes PROPERTIES FIXTURES_REQUIRED tiny_run TIMEOUT 60 LABELS "golden")
  add_test(NAME golden.raw_reproduces_before_issue13
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/pipeline_hashes.sh raw $<TARGET_FILE_DIR:gtos-coordinator> ${GTOS_DEPLOY_DIR}
      ${CMAKE_BINARY_DIR}/tests/tiny_raw_run ${GTOS_TEST_DATA}/pipeline_hashes_raw.txt)
  set_tests_properties(golden.raw_reproduces_before_issue13 PROPERTIES TIMEOUT 600 LABELS "golden"
    ENVIRONMENT "GTOS_CACHE_DIR=${CMAKE_BINARY_DIR}/test-cache")
  add_custom_target(update-pipeline-hashes
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/pipeline_hashes.sh update $<TARGET_FILE_DIR:gtos-coordinator> ${GTOS_DEPLOY_DIR}
      ${GTOS_TEST_DATA}/pipeline_hashes.txt
    DEPENDS gtos-coordinator gtos
    COMMENT "Recording the tiny pipeline's output hashes in tests/data/pipeline_hashes.txt"
    USES_TERMINAL)
endif()
