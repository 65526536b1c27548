gtos_test(planner_test SOURCES spiral_test.cc planner_test.cc rollout_test.cc frenet_planner_test.cc LIBS gtos_planner gtos_control)
# Its own binaries: they count allocations (tests/support/alloc_counter.h replaces malloc and operator new).
gtos_test(planner_alloc_test SOURCES alloc_test.cc LIBS gtos_planner gtos_control gtos_test_alloc)
gtos_test(frenet_alloc_test SOURCES frenet_alloc_test.cc LIBS gtos_planner gtos_control gtos_test_alloc)
