add_library(gtos_control STATIC
  pure_pursuit.cc
  solo_laps.cc
)
target_link_libraries(gtos_control PUBLIC gtos_raceline gtos_sim gtos_track gtos_core)
