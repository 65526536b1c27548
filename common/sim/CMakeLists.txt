add_library(gtos_sim STATIC
  collision.cc
  lidar.cc
  vehicle.cc
  world.cc
)
target_link_libraries(gtos_sim PUBLIC gtos_track gtos_core PRIVATE gtos_yaml)
