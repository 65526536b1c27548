#include "common/rl/gae.h"

#include "common/core/error.h"

namespace gtos::rl {

void ComputeGae(std::span<const float> rewards, std::span<const float> values, std::span<const float> dones,
                std::span<const float> next_value, std::span<const float> next_done, int steps, int envs, double gamma,
                double lambda, std::span<float> advantages, std::span<float> returns) {
  const auto n = static_cast<std::size_t>(steps) * static_cast<std::size_t>(envs);
  GTOS_CHECK(rewards.size() == n && values.size() == n && dones.size() == n && advantages.size() == n &&
                 returns.size() == n && next_value.size() == static_cast<std::size_t>(envs) &&
                 next_done.size() == static_cast<std::size_t>(envs),
             "GAE buffers must hold steps x envs entries");
  const float g = static_cast<float>(gamma);
  const float gl = static_cast<float>(gamma * lambda);
  for (int e = 0; e < envs; ++e) {
    float last = 0.0f;
    for (int t = steps - 1; t >= 0; --t) {
      const std::size_t i = static_cast<std::size_t>(t) * envs + e;
      float nonterminal, next_v;
      if (t == steps - 1) {
        nonterminal = 1.0f - next_done[static_cast<std::size_t>(e)];
        next_v = next_value[static_cast<std::size_t>(e)];
      } else {
        nonterminal = 1.0f - dones[i + envs];
        next_v = values[i + envs];
      }
      const float delta = rewards[i] + g * next_v * nonterminal - values[i];
      last = delta + gl * nonterminal * last;
      advantages[i] = last;
      returns[i] = last + values[i];
    }
  }
}

}  // namespace gtos::rl
