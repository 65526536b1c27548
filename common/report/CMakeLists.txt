# A run's report.json / report.md, laid out as the paper's tables (from the stages' JSON).
add_library(gtos_report STATIC tables.cc)
target_link_libraries(gtos_report PUBLIC gtos_core nlohmann_json::nlohmann_json PRIVATE gtos_config gtos_io gtos_stats gtos_objective gtos_options)
# One replayed start as a picture (the race stage's Fig. 4 and `gtos race-replay --render`).
add_library(gtos_replay_figure STATIC replay_figure.cc)
target_link_libraries(gtos_replay_figure PUBLIC gtos_task_race gtos_track PRIVATE gtos_viz gtos_options)
