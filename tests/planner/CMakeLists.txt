gtos_test(planner_test SOURCES spiral_test.cc planner_test.cc rollout_test.cc LIBS gtos_planner gtos_control)
