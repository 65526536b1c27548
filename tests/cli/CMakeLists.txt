# The `gtos` executable run as a user would: exit codes and one-line errors on bad input.
set(GTOS_BIN $<TARGET_FILE:gtos>)
set(T ${GTOS_DEPLOY_DIR}/tracks)
set(BAD ${CMAKE_CURRENT_BINARY_DIR}/bad)

add_test(NAME cli.help COMMAND ${GTOS_BIN} sim --help)
set_tests_properties(cli.help PROPERTIES PASS_REGULAR_EXPRESSION "--track" TIMEOUT 30)

add_test(NAME cli.sim_spielberg_json COMMAND ${GTOS_BIN} sim --track ${T}/Spielberg --laps 1 --json)
set_tests_properties(cli.sim_spielberg_json PROPERTIES
  PASS_REGULAR_EXPRESSION "\"laps_completed\":1.*" FAIL_REGULAR_EXPRESSION "\"collision\":true" TIMEOUT 120)

# Bad track folders made by the bad_inputs test fixture script.
add_test(NAME cli.make_bad_tracks COMMAND ${CMAKE_COMMAND} -DSRC=${T}/Spielberg -DOUT=${BAD}
  -P ${CMAKE_CURRENT_SOURCE_DIR}/make_bad_tracks.cmake)
set_tests_properties(cli.make_bad_tracks PROPERTIES FIXTURES_SETUP bad_tracks TIMEOUT 60)

function(gtos_expect_error name regex)
  string(JOIN " " cmdline ${ARGN})
  add_test(NAME cli.bad.${name} COMMAND ${CMAKE_COMMAND} "-DCMD=${cmdline}" "-DREGEX=${regex}"
    -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_error.cmake)
  set_tests_properties(cli.bad.${name} PROPERTIES FIXTURES_REQUIRED bad_tracks TIMEOUT 60)
endfunction()

gtos_expect_error(missing_folder "gtos: error: .*does-not-exist: track folder not found"
  ${GTOS_BIN} sim --track ${BAD}/does-not-exist)
gtos_expect_error(bad_yaml "gtos: error: .*Spielberg_map.yaml: malformed YAML"
  ${GTOS_BIN} sim --track ${BAD}/bad_yaml/Spielberg)
gtos_expect_error(no_resolution "gtos: error: .*Spielberg_map.yaml: missing key 'resolution'"
  ${GTOS_BIN} sim --track ${BAD}/no_resolution/Spielberg)
gtos_expect_error(bad_image "gtos: error: .*Spielberg_map.png: not a PNG or PGM image"
  ${GTOS_BIN} sim --track ${BAD}/bad_image/Spielberg)
gtos_expect_error(missing_image "gtos: error: .*Spielberg_map.png: map image not found"
  ${GTOS_BIN} sim --track ${BAD}/missing_image/Spielberg)
gtos_expect_error(bad_columns "gtos: error: .*Spielberg_centerline.csv:[0-9]+: expected 4 columns"
  ${GTOS_BIN} sim --track ${BAD}/bad_columns/Spielberg)
gtos_expect_error(nan_raceline "gtos: error: .*Spielberg_raceline.csv:[0-9]+: field 2 is not finite"
  ${GTOS_BIN} sim --track ${BAD}/nan_raceline/Spielberg)
gtos_expect_error(text_field "gtos: error: .*Spielberg_centerline.csv:[0-9]+: field 1 'abc' is not a number"
  ${GTOS_BIN} sim --track ${BAD}/text_field/Spielberg)
gtos_expect_error(outside_start "gtos: error: .*outside the drivable corridor"
  ${GTOS_BIN} sim --track ${T}/Spielberg --start-d 5)
gtos_expect_error(bad_vehicle_key "gtos: error: .*unknown key 'mass'"
  ${GTOS_BIN} sim --track ${T}/Spielberg --vehicle ${CMAKE_CURRENT_SOURCE_DIR}/bad_vehicle.yaml)

# The lattice planner from the command line: solo laps with the default agent, and a race.
set(AGENT ${GTOS_DEPLOY_DIR}/agents/default.yaml)
add_test(NAME cli.sim_agent_spielberg COMMAND ${GTOS_BIN} sim --track ${T}/Spielberg --agent ${AGENT} --laps 1 --json)
set_tests_properties(cli.sim_agent_spielberg PROPERTIES
  PASS_REGULAR_EXPRESSION "\"laps_completed\":1" FAIL_REGULAR_EXPRESSION "\"collision\":true" TIMEOUT 180)
add_test(NAME cli.race_json_video COMMAND ${GTOS_BIN} race --track ${T}/Oschersleben --ego ${AGENT} --opp ${AGENT}
  --duration 4 --json --render ${CMAKE_CURRENT_BINARY_DIR}/race.png --video ${CMAKE_CURRENT_BINARY_DIR}/race.avi)
set_tests_properties(cli.race_json_video PROPERTIES
  PASS_REGULAR_EXPRESSION "\"ego\":\\{.*\"f_agg\".*\"f_res\".*\"progress_m\".*\"opp\".*\"overtakes\"" TIMEOUT 180)
# The Frenet-frame planner (the unseen opponent of another kind): solo laps, and a race against it.
add_test(NAME cli.sim_frenet_spielberg COMMAND ${GTOS_BIN} sim --track ${T}/Spielberg --frenet --laps 1 --json)
set_tests_properties(cli.sim_frenet_spielberg PROPERTIES
  PASS_REGULAR_EXPRESSION "\"driver\":\"frenet planner\".*\"laps_completed\":1" FAIL_REGULAR_EXPRESSION "\"collision\":true" TIMEOUT 180)
add_test(NAME cli.race_frenet_opponent COMMAND ${GTOS_BIN} race --track ${T}/Spielberg --ego ${AGENT} --opp-planner frenet
  --ego-s 10 --side-by-side 0.7 --duration 6 --json)
set_tests_properties(cli.race_frenet_opponent PROPERTIES
  PASS_REGULAR_EXPRESSION "\"opp\":\{.*\"plans\":1[0-9][0-9],.*\"opp_planner\":\"frenet\"" TIMEOUT 180)
gtos_expect_error(race_lattice_needs_opp "gtos: error: race: --opp AGENT.yaml is needed"
  ${GTOS_BIN} race --track ${T}/Spielberg --ego ${AGENT})
gtos_expect_error(race_bad_agent "gtos: error: .*bad_vehicle.yaml: unknown key 'mu'"
  ${GTOS_BIN} race --track ${T}/Spielberg --ego ${CMAKE_CURRENT_SOURCE_DIR}/bad_vehicle.yaml --opp ${AGENT})

# gtos race-replay (the race stage's starts; its replay is checked against the stage in
# tests/coordinator/race_stage_test.cc): help, and a run directory without a config.
add_test(NAME cli.race_replay_help COMMAND ${GTOS_BIN} race-replay --help)
set_tests_properties(cli.race_replay_help PROPERTIES PASS_REGULAR_EXPRESSION "--start" TIMEOUT 30)
gtos_expect_error(race_replay_no_run "gtos: error: .*does-not-exist/config.yaml"
  ${GTOS_BIN} race-replay --run ${BAD}/does-not-exist --start 0)
