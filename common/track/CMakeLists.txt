add_library(gtos_track STATIC
  occupancy_map.cc
  polyline.cc
  track.cc
)
target_link_libraries(gtos_track PUBLIC gtos_core PRIVATE opencv_core opencv_imgproc opencv_imgcodecs gtos_yaml)
