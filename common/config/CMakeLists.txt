# A run's configuration, shared by every role: the run config (one strict-YAML section per stage;
# this library owns the list), the train section, and the stages' random streams.
add_library(gtos_config STATIC run_config.cc train_config.cc)
target_link_libraries(gtos_config PUBLIC gtos_nn gtos_core PRIVATE gtos_io gtos_yaml gtos_options)
