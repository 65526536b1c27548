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

# The prebuilt spiral table the install ships (deploy/install.cmake): built once with the
# project's own solver by gtos_spiral_lut into build/data/ (a stamp marks it done).
add_executable(gtos_spiral_lut spiral_lut_tool.cc)
target_link_libraries(gtos_spiral_lut PRIVATE gtos_planner gtos_options)
set(GTOS_SHIPPED_DATA_DIR ${CMAKE_BINARY_DIR}/data CACHE INTERNAL "built data the install ships (the spiral table)")
add_custom_command(OUTPUT ${GTOS_SHIPPED_DATA_DIR}/spiral_lut.stamp
  COMMAND ${CMAKE_COMMAND} -E make_directory ${GTOS_SHIPPED_DATA_DIR}
  COMMAND gtos_spiral_lut ${GTOS_SHIPPED_DATA_DIR}
  COMMAND ${CMAKE_COMMAND} -E touch ${GTOS_SHIPPED_DATA_DIR}/spiral_lut.stamp
  DEPENDS gtos_spiral_lut
  COMMENT "Building the spiral table the install ships")
add_custom_target(gtos_shipped_spiral_lut ALL DEPENDS ${GTOS_SHIPPED_DATA_DIR}/spiral_lut.stamp)
