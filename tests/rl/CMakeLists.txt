# PPO (issue 15): GAE, loss gradients, orthogonal init and clipping, CartPole, the policy file,
# the trainer's reproducibility, the racing environment; the allocation check in its own binary;
# the CleanRL oracle (CartPole-v1, seeds 1-3, label "oracle").
if(NOT TARGET gtos_rl)
  return()
endif()
gtos_test(rl_test SOURCES gae_test.cc loss_grad_test.cc nn_ext_test.cc cartpole_test.cc policy_file_test.cc ppo_test.cc
          racing_env_test.cc LIBS gtos_rl gtos_control)
target_compile_options(rl_test PRIVATE ${GTOS_OPT_EIGEN_WARNING_FIX})
# The oracle: three 500k-step CartPole runs (label "oracle": ctest -L oracle).
add_executable(rl_oracle_test oracle_test.cc)
target_link_libraries(rl_oracle_test PRIVATE gtos_rl gtos_test_support GTest::gtest_main)
target_compile_options(rl_oracle_test PRIVATE ${GTOS_OPT_EIGEN_WARNING_FIX})
gtest_discover_tests(rl_oracle_test DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900 LABELS oracle)
# Its own binary: it replaces malloc and the global operator new.
gtos_test(rl_alloc_test SOURCES alloc_test.cc LIBS gtos_rl gtos_test_alloc)
target_compile_options(rl_alloc_test PRIVATE ${GTOS_OPT_EIGEN_WARNING_FIX})
# gtos-trainer ppo / ppo-eval (and gtos sim --policy when gtos is built) end to end.
if(TARGET gtos-trainer)
  gtos_test(rl_cli_test SOURCES ppo_cli_test.cc LIBS gtos_rl)
  target_compile_definitions(rl_cli_test PRIVATE GTOS_TRAINER_BIN="$<TARGET_FILE:gtos-trainer>")
  add_dependencies(rl_cli_test gtos-trainer)
  if(TARGET gtos)
    target_compile_definitions(rl_cli_test PRIVATE GTOS_BIN="$<TARGET_FILE:gtos>")
    add_dependencies(rl_cli_test gtos)
  endif()
endif()
