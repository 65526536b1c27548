gtos_test(nn_test SOURCES mlp_test.cc optim_test.cc model_file_test.cc train_test.cc LIBS gtos_nn gtos_io)
target_compile_options(nn_test PRIVATE ${GTOS_OPT_EIGEN_WARNING_FIX})
# Its own binary: it replaces malloc and the global operator new.
gtos_test(nn_alloc_test SOURCES alloc_test.cc LIBS gtos_nn gtos_test_alloc)
target_compile_options(nn_alloc_test PRIVATE ${GTOS_OPT_EIGEN_WARNING_FIX})
# The regret fit (common/regret, common/config train section) and gtos-trainer end to end.
if(TARGET gtos-trainer AND TARGET gtos_game)
  gtos_test(trainer_test SOURCES trainer_test.cc LIBS gtos_regret gtos_config gtos_game gtos_io)
  target_compile_definitions(trainer_test PRIVATE GTOS_TRAINER_BIN="$<TARGET_FILE:gtos-trainer>")
  add_dependencies(trainer_test gtos-trainer)
endif()
