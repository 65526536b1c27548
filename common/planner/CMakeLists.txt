add_library(gtos_planner STATIC
  agent.cc
  frenet_planner.cc
  lattice_planner.cc
  race_setup.cc
  rollout.cc
  spiral.cc
  spiral_lut.cc
)
target_link_libraries(gtos_planner PUBLIC gtos_control gtos_raceline gtos_sim gtos_track gtos_core PRIVATE gtos_yaml gtos_io)
