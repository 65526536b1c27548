add_library(gtos_viz STATIC
  map_canvas.cc
  plot.cc
)
target_link_libraries(gtos_viz PUBLIC gtos_track PRIVATE gtos_io opencv_core opencv_imgproc opencv_imgcodecs)
