# Hostile input (issue 18): ctest -L hostile. One test per class of input (hostile_test.sh), each
# trying many malformed or hostile inputs made by the test itself and asserting exit code 1, one
# line that names the file or flag, and no file written or changed. The run directories, datasets
# and models are damaged copies of the tiny pipeline run of tests/golden (fixture tiny_run).
if(TARGET gtos AND TARGET gtos-coordinator AND TARGET gtos-worker AND TARGET gtos-trainer)
  set(_domain 60)
  foreach(c maps agents configs flags rundirs datasets models processes bundles bus store disk)
    add_test(NAME hostile.${c}
      COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/hostile_test.sh ${c} $<TARGET_FILE_DIR:gtos> ${GTOS_DEPLOY_DIR}
        ${GTOS_TINY_RUN} ${_domain})
    set_tests_properties(hostile.${c} PROPERTIES TIMEOUT 600 LABELS "hostile"
      ENVIRONMENT "GTOS_CACHE_DIR=${CMAKE_BINARY_DIR}/test-cache")
    if(c STREQUAL "rundirs" OR c STREQUAL "datasets" OR c STREQUAL "models" OR c STREQUAL "flags" OR c STREQUAL "configs"
       OR c STREQUAL "bundles" OR c STREQUAL "bus" OR c STREQUAL "store")
      set_tests_properties(hostile.${c} PROPERTIES FIXTURES_REQUIRED tiny_run)
    endif()
    if(c STREQUAL "processes" OR c STREQUAL "bus")
      set_tests_properties(hostile.${c} PROPERTIES LABELS "hostile;dds")
    endif()
    if(c STREQUAL "disk")
      set_tests_properties(hostile.${c} PROPERTIES SKIP_RETURN_CODE 77)
    endif()
    math(EXPR _domain "${_domain} + 1")
  endforeach()
endif()
