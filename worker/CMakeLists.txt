# Race client side: the `gtos` command (simulate, race, race lines, pull models, monitor).
add_executable(gtos gtos_main.cc race_command.cc raceline_command.cc sim_command.cc)
target_link_libraries(gtos PRIVATE gtos_planner gtos_control gtos_raceline gtos_viz gtos_sim gtos_track gtos_core
  CLI11::CLI11 nlohmann_json::nlohmann_json opencv_core opencv_imgproc opencv_videoio)
