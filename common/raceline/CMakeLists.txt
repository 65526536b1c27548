add_library(gtos_raceline STATIC
  clearance.cc
  velocity_profile.cc
)
target_link_libraries(gtos_raceline PUBLIC gtos_track gtos_sim gtos_core)
