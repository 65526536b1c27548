gtos_test(config_test SOURCES run_config_test.cc stage_registry_test.cc LIBS gtos_config gtos_io)
