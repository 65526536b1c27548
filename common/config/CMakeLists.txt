# A run's configuration, shared by every role: the run config (the run-wide sections and one
# strict-YAML section per stage), the train section, the stages' random streams, and the stage
# registry (stage.h). Every stage's common part (common/stages/) is compiled into this library by
# its gtos_stage() line in common/CMakeLists.txt: every role that reads a config knows every
# section.
add_library(gtos_config STATIC run_config.cc stage.cc train_config.cc)
target_link_libraries(gtos_config PUBLIC gtos_nn gtos_core nlohmann_json::nlohmann_json PRIVATE gtos_io gtos_yaml gtos_options)
