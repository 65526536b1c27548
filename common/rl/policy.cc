#include "common/rl/policy.h"

#include <algorithm>
#include <cmath>

#include "common/core/error.h"
#include "common/nn/distributions.h"
#include "common/rl/ppo_loss.h"

namespace gtos::rl {
namespace {

Eigen::Index Pad(Eigen::Index n) { return (n + nn::ParamLayout::kAlign - 1) / nn::ParamLayout::kAlign * nn::ParamLayout::kAlign; }

std::vector<double> Gains(int layers, double head_gain) {
  std::vector<double> g(static_cast<std::size_t>(layers), std::sqrt(2.0));
  g.back() = head_gain;
  return g;
}

}  // namespace

const char* PolicyKindName(PolicyKind k) { return k == PolicyKind::kDiscrete ? "discrete" : "continuous"; }

nn::MlpSpec PolicyShape::actor() const {
  nn::MlpSpec s;
  s.sizes = {obs_dim};
  s.sizes.insert(s.sizes.end(), hidden.begin(), hidden.end());
  s.sizes.push_back(head);
  s.activation = activation;
  return s;
}

nn::MlpSpec PolicyShape::critic() const {
  nn::MlpSpec s = actor();
  s.sizes.back() = 1;
  return s;
}

void PolicyShape::Validate() const {
  if (obs_dim < 1 || obs_dim > 100000) throw Error("policy: observation size " + std::to_string(obs_dim) + " is outside [1, 100000]");
  if (kind == PolicyKind::kDiscrete && (head < 2 || head > 4096)) throw Error("policy: a discrete policy needs 2 to 4096 actions");
  if (kind == PolicyKind::kContinuous && (head < 1 || head > kMaxActionDim)) {
    throw Error("policy: a continuous action has 1 to " + std::to_string(kMaxActionDim) + " dimensions");
  }
  if (hidden.empty()) throw Error("policy: give at least one hidden layer");
  actor().Validate();
}

PolicyLayout::PolicyLayout(const PolicyShape& shape)
    : actor_spec_(shape.actor()), critic_spec_(shape.critic()), actor_(actor_spec_), critic_(critic_spec_) {
  critic_off_ = actor_.size();
  log_std_off_ = critic_off_ + critic_.size();
  size_ = log_std_off_ + (shape.kind == PolicyKind::kContinuous ? Pad(shape.head) : 0);
}

void InitPolicyParams(const PolicyShape& shape, const PolicyLayout& layout, Rng* rng, std::span<float> params) {
  GTOS_CHECK(static_cast<Eigen::Index>(params.size()) == layout.size(), "policy parameter vector has the wrong size");
  std::fill(params.begin(), params.end(), 0.0f);
  const int layers = layout.actor_spec().num_layers();
  const std::vector<double> ga = Gains(layers, 0.01), gc = Gains(layers, 1.0);
  nn::InitOrthogonal<float>(layout.actor_spec(), layout.actor(), ga, rng,
                            params.subspan(static_cast<std::size_t>(layout.actor_offset()), static_cast<std::size_t>(layout.actor().size())));
  nn::InitOrthogonal<float>(layout.critic_spec(), layout.critic(), gc, rng,
                            params.subspan(static_cast<std::size_t>(layout.critic_offset()), static_cast<std::size_t>(layout.critic().size())));
  (void)shape;  // log_std stays 0 (torch.zeros)
}

bool PolicyModel::operator==(const PolicyModel& o) const {
  return shape == o.shape && params.size() == o.params.size() && params == o.params && normalize_obs == o.normalize_obs &&
         obs_mean.size() == o.obs_mean.size() && obs_mean == o.obs_mean && obs_scale.size() == o.obs_scale.size() &&
         obs_scale == o.obs_scale && obs_clip == o.obs_clip && action_low == o.action_low && action_high == o.action_high &&
         env == o.env && training == o.training;
}

float SampleAction(PolicyKind kind, const float* head, const float* log_std, int n, Rng* rng, int* index,
                   float* values, float* scratch) {
  if (kind == PolicyKind::kDiscrete) {
    nn::LogSoftmax(head, n, scratch);
    int a = 0;
    if (rng == nullptr) {
      for (int i = 1; i < n; ++i) {
        if (head[i] > head[a]) a = i;
      }
    } else {
      const double u = rng->Uniform();
      double cum = 0.0;
      a = n - 1;
      for (int i = 0; i < n; ++i) {
        cum += std::exp(static_cast<double>(scratch[i]));
        if (u < cum) {
          a = i;
          break;
        }
      }
    }
    *index = a;
    return scratch[a];
  }
  for (int i = 0; i < n; ++i) {
    values[i] = rng == nullptr ? head[i] : head[i] + std::exp(log_std[i]) * static_cast<float>(rng->Normal());
  }
  *index = 0;
  return nn::GaussianLogProb(values, head, log_std, n);
}

PolicyRunner::PolicyRunner(const PolicyModel& model)
    : model_(model), layout_(model.shape), x_(model.shape.obs_dim, 1), wa_(layout_.actor_spec(), 1), wc_(layout_.critic_spec(), 1),
      scratch_(static_cast<std::size_t>(model.shape.head)) {
  model.shape.Validate();
  GTOS_CHECK(model.params.size() == layout_.size(), "policy parameters differ from the layout");
  GTOS_CHECK(!model.normalize_obs || (model.obs_mean.size() == model.shape.obs_dim && model.obs_scale.size() == model.shape.obs_dim),
             "observation normalization size");
  GTOS_CHECK(model.shape.kind == PolicyKind::kDiscrete ||
                 (static_cast<int>(model.action_low.size()) == model.shape.head && model.action_high.size() == model.action_low.size()),
             "continuous policy without its action box");
}

void PolicyRunner::Normalize(std::span<const float> raw_obs) {
  GTOS_CHECK(static_cast<int>(raw_obs.size()) == model_.shape.obs_dim, "observation size differs from the policy's");
  float* x = x_.data();
  if (!model_.normalize_obs) {
    std::copy(raw_obs.begin(), raw_obs.end(), x);
    return;
  }
  const float c = model_.obs_clip;
  for (int i = 0; i < model_.shape.obs_dim; ++i) {
    const float z = (raw_obs[static_cast<std::size_t>(i)] - model_.obs_mean[i]) / model_.obs_scale[i];
    x[i] = std::clamp(z, -c, c);
  }
}

void PolicyRunner::Act(std::span<const float> raw_obs, bool deterministic, Rng* rng, int* index, std::span<float> values) {
  Normalize(raw_obs);
  nn::ForwardChunk<float>(layout_.actor_spec(), layout_.actor(), model_.params.data() + layout_.actor_offset(), x_, 0, 1, &wa_);
  const float* head = wa_.act.back().data();
  const int n = model_.shape.head;
  if (model_.shape.kind == PolicyKind::kDiscrete) {
    SampleAction(model_.shape.kind, head, nullptr, n, deterministic ? nullptr : rng, index, nullptr, scratch_.data());
    return;
  }
  GTOS_CHECK(static_cast<int>(values.size()) == n, "action buffer size differs from the policy's");
  SampleAction(model_.shape.kind, head, model_.params.data() + layout_.log_std_offset(), n, deterministic ? nullptr : rng, index,
               values.data(), scratch_.data());
  for (int i = 0; i < n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    values[k] = std::clamp(values[k], model_.action_low[k], model_.action_high[k]);
  }
}

float PolicyRunner::Value(std::span<const float> raw_obs) {
  Normalize(raw_obs);
  nn::ForwardChunk<float>(layout_.critic_spec(), layout_.critic(), model_.params.data() + layout_.critic_offset(), x_, 0, 1, &wc_);
  return wc_.act.back()(0, 0);
}

std::span<const float> PolicyRunner::last_head() const {
  return {wa_.act.back().data(), static_cast<std::size_t>(model_.shape.head)};
}

}  // namespace gtos::rl
