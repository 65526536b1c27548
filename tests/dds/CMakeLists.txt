# The distributed pipeline with real processes on loopback DDS (pipeline_test.sh); each
# scenario on its own DDS domain so that they can run in parallel.
if(TARGET gtos-worker AND TARGET gtos-coordinator AND TARGET gtos-trainer AND TARGET gtos)
  add_executable(gtos_forge_results forge_results.cc)
  target_link_libraries(gtos_forge_results PRIVATE gtos_dds gtos_options)
  set(_domain 40)
  foreach(s identical model kill-worker restart-coordinator late-worker bad-results multihost secure)
    add_test(NAME dds_pipeline.${s}
      COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/pipeline_test.sh ${s} $<TARGET_FILE_DIR:gtos-worker> ${GTOS_DEPLOY_DIR} ${_domain})
    set_tests_properties(dds_pipeline.${s} PROPERTIES TIMEOUT 400 SKIP_RETURN_CODE 77 LABELS "dds;integration")
    if(s STREQUAL "secure")
      set_tests_properties(dds_pipeline.${s} PROPERTIES LABELS "dds;integration;security")
    endif()
    if(s STREQUAL "multihost")
      set_tests_properties(dds_pipeline.${s} PROPERTIES LABELS "dds;integration;netns" RUN_SERIAL TRUE)
    endif()
    math(EXPR _domain "${_domain} + 1")
  endforeach()
endif()
