# PPO (issue 15: Table 1, the single-agent comparison): CleanRL's discrete and continuous PPO on
# common/nn, GAE, the CleanRL normalizing wrappers, vectorized environments rolled out in
# parallel, the policy file, CartPole-v1 (the oracle) and the F1TENTH racing environment on
# common/sim, and the Table 1 trial protocol for a policy.
if(NOT (TARGET gtos_nn AND TARGET gtos_io))
  message(STATUS "gtos_rl: not built (needs the nn and io areas)")
  return()
endif()
add_library(gtos_rl STATIC
  cartpole.cc
  evaluate.cc
  gae.cc
  policy.cc
  policy_file.cc
  ppo.cc
  racing_env.cc
  running_stats.cc
)
target_link_libraries(gtos_rl PUBLIC gtos_nn gtos_control gtos_sim gtos_track gtos_io gtos_core nlohmann_json::nlohmann_json
  PRIVATE gtos_options)
target_compile_options(gtos_rl PRIVATE ${GTOS_OPT_EIGEN_WARNING_FIX})
