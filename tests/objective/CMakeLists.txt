gtos_test(objective_test SOURCES evaluation_test.cc segment_simulator_test.cc population_file_test.cc space_test.cc
          online_racer_test.cc racer_bundle_test.cc
          LIBS gtos_objective gtos_planner gtos_io gtos_test_forge)
