// GAE against sequences worked out by hand (γ = λ = 0.5, so every number is exact in float).
#include <gtest/gtest.h>

#include <vector>

#include "common/rl/gae.h"

namespace gtos::rl {
namespace {

// Two envs, four steps, laid out [t * 2 + e].
//  env 0: rewards 1 2 3 4, values 0.5 1 1.5 2, an episode ends at step 1 (dones[2] = 1: obs 2 is
//         a reset), bootstrap V = 4 (next_done 0):
//    t=3: δ = 4 + 0.5·4 − 2 = 4                A = 4
//    t=2: δ = 3 + 0.5·2 − 1.5 = 2.5            A = 2.5 + 0.25·4 = 3.5
//    t=1: δ = 2 + 0 − 1 = 1 (episode end)      A = 1
//    t=0: δ = 1 + 0.5·1 − 0.5 = 1              A = 1 + 0.25·1 = 1.25
//  env 1: rewards 1 1 1 1, values 0, the last step ends an episode (next_done 1), so the
//         bootstrap V = 100 is ignored:
//    A3 = 1, A2 = 1 + 0.25 = 1.25, A1 = 1 + 0.3125 = 1.3125, A0 = 1 + 0.328125 = 1.328125
TEST(Gae, HandComputedWithEpisodeEndsAndBootstrap) {
  const std::vector<float> rewards{1, 1, 2, 1, 3, 1, 4, 1};
  const std::vector<float> values{0.5f, 0, 1, 0, 1.5f, 0, 2, 0};
  const std::vector<float> dones{0, 0, 0, 0, 1, 0, 0, 0};
  const std::vector<float> next_value{4, 100}, next_done{0, 1};
  std::vector<float> adv(8), ret(8);
  ComputeGae(rewards, values, dones, next_value, next_done, 4, 2, 0.5, 0.5, adv, ret);
  const std::vector<float> want_adv{1.25f, 1.328125f, 1, 1.3125f, 3.5f, 1.25f, 4, 1};
  for (int i = 0; i < 8; ++i) {
    EXPECT_EQ(adv[i], want_adv[i]) << i;
    EXPECT_EQ(ret[i], want_adv[i] + values[i]) << i;
  }
}

// The bootstrap of an unfinished rollout: env 1 again with next_done 0, t = 3 gets
// δ = 1 + 0.5·100 = 51, and the earlier steps carry it: A2 = 1 + 0.25·51 = 13.75, ...
TEST(Gae, BootstrapsAnUnfinishedRollout) {
  const std::vector<float> rewards{1, 1, 1, 1}, values{0, 0, 0, 0}, dones{0, 0, 0, 0};
  const std::vector<float> next_value{100}, next_done{0};
  std::vector<float> adv(4), ret(4);
  ComputeGae(rewards, values, dones, next_value, next_done, 4, 1, 0.5, 0.5, adv, ret);
  EXPECT_EQ(adv[3], 51.0f);
  EXPECT_EQ(adv[2], 13.75f);
  EXPECT_EQ(adv[1], 4.4375f);
  EXPECT_EQ(adv[0], 2.109375f);
}

// λ = 1, γ = 1 and no ends: advantages are the plain returns-to-go minus the value.
TEST(Gae, LambdaOneIsMonteCarlo) {
  const std::vector<float> rewards{1, 2, 3}, values{0.5f, 0.25f, 0.125f}, dones{0, 0, 0};
  const std::vector<float> next_value{0}, next_done{1};
  std::vector<float> adv(3), ret(3);
  ComputeGae(rewards, values, dones, next_value, next_done, 3, 1, 1.0, 1.0, adv, ret);
  EXPECT_EQ(ret[0], 6.0f);
  EXPECT_EQ(ret[1], 5.0f);
  EXPECT_EQ(ret[2], 3.0f);
  EXPECT_EQ(adv[0], 5.5f);
}

}  // namespace
}  // namespace gtos::rl
