# The `gtos` command: the user's race client and tools (sim, race, race-replay, raceline, run,
# monitor, pull-model). It links common/ only; `gtos run` starts the role programs as processes.
add_executable(gtos gtos_main.cc bus_commands.cc race_command.cc race_replay_command.cc race_video.cc
  outputs.cc pull.cc raceline_command.cc racer_race.cc report_command.cc run_command.cc sim_command.cc)
target_link_libraries(gtos PRIVATE gtos_task_race gtos_objective gtos_report gtos_replay_figure gtos_config gtos_dds gtos_io gtos_planner gtos_control gtos_raceline
  gtos_viz gtos_sim gtos_track gtos_core CLI11::CLI11 nlohmann_json::nlohmann_json opencv_core opencv_imgproc
  opencv_videoio)
# `gtos sim --policy` (issue 15): PPO policies.
if(TARGET gtos_rl)
  target_sources(gtos PRIVATE sim_policy.cc)
  target_compile_definitions(gtos PRIVATE GTOS_HAVE_RL=1)
  target_link_libraries(gtos PRIVATE gtos_rl)
endif()
