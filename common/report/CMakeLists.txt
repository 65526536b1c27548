# A run's report.json / report.md, laid out as the paper's tables (from the stages' JSON).
add_library(gtos_report STATIC tables.cc)
target_link_libraries(gtos_report PUBLIC gtos_core nlohmann_json::nlohmann_json PRIVATE gtos_config gtos_io gtos_options)
