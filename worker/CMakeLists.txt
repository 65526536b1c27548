# Race client side: the `gtos` command (simulate, race, race lines, pull models, monitor).
add_executable(gtos gtos_main.cc bus_commands.cc race_command.cc race_video.cc raceline_command.cc run_command.cc sim_command.cc)
target_compile_definitions(gtos PRIVATE GTOS_DEPLOY_DIR="${GTOS_DEPLOY_DIR}")
target_link_libraries(gtos PRIVATE gtos_dds gtos_io gtos_planner gtos_control gtos_raceline gtos_viz gtos_sim gtos_track gtos_core
  CLI11::CLI11 nlohmann_json::nlohmann_json opencv_core opencv_imgproc opencv_videoio)
# `gtos sim --policy` (issue 15): PPO policies.
if(TARGET gtos_rl)
  target_sources(gtos PRIVATE sim_policy.cc)
  target_compile_definitions(gtos PRIVATE GTOS_HAVE_RL=1)
  target_link_libraries(gtos PRIVATE gtos_rl)
endif()

# gtos-worker (and the loop gtos-trainer --watch shares): needs the stage runners.
if(TARGET gtos_coordinator_lib)
  add_library(gtos_worker_lib STATIC worker_loop.cc)
  target_include_directories(gtos_worker_lib PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(gtos_worker_lib PUBLIC gtos_coordinator_lib gtos_dds gtos_io PRIVATE gtos_options)
  # `gtos race-replay` needs the race stage.
  target_sources(gtos PRIVATE race_replay_command.cc)
  target_compile_definitions(gtos PRIVATE GTOS_HAVE_COORDINATOR=1)
  target_link_libraries(gtos PRIVATE gtos_coordinator_lib)
  add_executable(gtos-worker worker_main.cc)
  target_link_libraries(gtos-worker PRIVATE gtos_worker_lib CLI11::CLI11 gtos_options)
endif()
