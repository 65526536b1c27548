// `gtos sim --policy FILE` (issue 15): drive a trained PPO policy (gtos-trainer ppo) solo on a
// track and print the same result as `gtos sim` does for pure pursuit.
#pragma once

#include <cstdint>
#include <string>

namespace gtos::cli {

struct SimPolicyArgs {
  std::string track, policy, render;
  int laps = 1;
  double start_s = 0.0, start_d = 0.0, time_limit = 0.0;
  std::uint64_t seed = 1;
  bool json = false;
  bool stochastic = false;  // sample actions instead of the policy's mode
};

// Exit status as `gtos sim`: 0 when all laps were completed without collision, 3 otherwise.
int RunSimPolicy(const SimPolicyArgs& a);

}  // namespace gtos::cli
