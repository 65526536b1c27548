gtos_test(raceline_test
  SOURCES sparse_qp_test.cc min_curvature_test.cc shipped_tracks_test.cc
  LIBS gtos_raceline gtos_control Eigen3::Eigen)

# The command as a user runs it: JSON figures, and one-line errors on bad input.
if(TARGET gtos)
  set(T ${GTOS_DEPLOY_DIR}/tracks)
  add_test(NAME cli.raceline_help COMMAND $<TARGET_FILE:gtos> raceline --help)
  set_tests_properties(cli.raceline_help PROPERTIES PASS_REGULAR_EXPRESSION "--safety-margin" TIMEOUT 30)
  add_test(NAME cli.raceline_spielberg_json COMMAND $<TARGET_FILE:gtos> raceline --track ${T}/Spielberg
    --out ${CMAKE_CURRENT_BINARY_DIR}/spielberg_mincurv.csv --json)
  set_tests_properties(cli.raceline_spielberg_json PROPERTIES TIMEOUT 120 PASS_REGULAR_EXPRESSION
    "\"converged\":true.*\"lap_time_s\":.*\"reference_lap_time_s\":.*\"solve_time_s\":")
  add_test(NAME cli.raceline_missing_track COMMAND ${CMAKE_COMMAND}
    "-DCMD=$<TARGET_FILE:gtos> raceline --track ${CMAKE_CURRENT_BINARY_DIR}/does-not-exist --out x.csv"
    "-DREGEX=gtos: error: .*does-not-exist: track folder not found"
    -P ${PROJECT_SOURCE_DIR}/tests/cli/expect_error.cmake)
  set_tests_properties(cli.raceline_missing_track PROPERTIES TIMEOUT 60)
endif()

# Bad centerlines: one-line errors naming the file and the fix.
if(TARGET gtos)
  set(BADRL ${CMAKE_CURRENT_BINARY_DIR}/bad)
  add_test(NAME cli.raceline_make_bad COMMAND ${CMAKE_COMMAND} -DSRC=${GTOS_DEPLOY_DIR}/tracks/Spielberg
    -DOUT=${BADRL} -P ${CMAKE_CURRENT_SOURCE_DIR}/make_bad_centerlines.cmake)
  set_tests_properties(cli.raceline_make_bad PROPERTIES FIXTURES_SETUP bad_centerlines TIMEOUT 60)
  foreach(kind_regex "open;the centerline is open" "nan;field 3 is not finite" "few;needs at least 10")
    list(GET kind_regex 0 kind)
    list(GET kind_regex 1 regex)
    add_test(NAME cli.raceline_bad_${kind} COMMAND ${CMAKE_COMMAND}
      "-DCMD=$<TARGET_FILE:gtos> raceline --track ${BADRL}/${kind}/Spielberg --out ${BADRL}/x.csv"
      "-DREGEX=gtos: error: .*Spielberg_centerline.csv.*${regex}"
      -P ${PROJECT_SOURCE_DIR}/tests/cli/expect_error.cmake)
    set_tests_properties(cli.raceline_bad_${kind} PROPERTIES FIXTURES_REQUIRED bad_centerlines TIMEOUT 60)
  endforeach()
endif()
