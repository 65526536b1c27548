# Game trees and CFR (issue 6): tabular two-player zero-sum games on flat arrays, CFR / CFR+,
# exact best response and NashConv, test fixtures, the Objective-Space game model (enumeration
# over a SegmentSimulator with prefix sharing), regret targets, features and the dataset writer.
add_library(gtos_game STATIC
  best_response.cc
  cfr.cc
  dataset.cc
  features.cc
  fixtures.cc
  objective_game.cc
  tabular_game.cc
)
target_link_libraries(gtos_game PUBLIC gtos_io gtos_core nlohmann_json::nlohmann_json)
