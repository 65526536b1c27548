gtos_test(game_test
  SOURCES tabular_game_test.cc best_response_test.cc cfr_test.cc objective_game_test.cc dataset_test.cc
  LIBS gtos_game gtos_io)
