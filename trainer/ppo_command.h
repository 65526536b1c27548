// `gtos-trainer ppo` (issue 15): trains a PPO policy on the F1TENTH racing env of a track (or on
// CartPole-v1, the CleanRL oracle), and `gtos-trainer ppo-eval`: the Table 1 trials of a policy.
// Self-contained (main.cc hands argv over when the first word is ppo / ppo-eval).
#pragma once

namespace gtos::trainer {

int PpoMain(int argc, char** argv);      // argv[0] = "ppo"
int PpoEvalMain(int argc, char** argv);  // argv[0] = "ppo-eval"

}  // namespace gtos::trainer
