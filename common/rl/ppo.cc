#include "common/rl/ppo.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "common/core/error.h"
#include "common/nn/grad_clip.h"
#include "common/rl/gae.h"

namespace gtos::rl {
namespace {

constexpr std::uint64_t kInitStream = 1;
constexpr std::uint64_t kShuffleStream = 2;
constexpr std::uint64_t kEnvStream = 1000;
constexpr std::uint64_t kActionStream = 2000;

double Seconds(std::chrono::steady_clock::time_point a, std::chrono::steady_clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

PolicyShape ShapeFor(const PpoConfig& c, const Env& env) {
  PolicyShape s;
  const ActionSpace& a = env.action_space();
  s.kind = a.discrete ? PolicyKind::kDiscrete : PolicyKind::kContinuous;
  s.obs_dim = env.obs_dim();
  s.head = a.head_size();
  s.hidden = c.hidden;
  s.activation = nn::Activation::kTanh;
  s.Validate();
  return s;
}

}  // namespace

void PpoConfig::Validate() const {
  auto bad = [](const std::string& what) { throw Error("ppo: " + what); };
  if (num_envs < 1 || num_envs > 256) bad("--envs " + std::to_string(num_envs) + " is outside [1, 256]");
  if (num_steps < 1 || num_steps > 1000000) bad("--env-steps " + std::to_string(num_steps) + " is outside [1, 1000000]");
  if (total_steps < batch_size()) {
    bad("--steps " + std::to_string(total_steps) + " is less than one batch (--envs x --env-steps = " +
        std::to_string(batch_size()) + ")");
  }
  if (num_minibatches < 1 || batch_size() % num_minibatches != 0) {
    bad("--minibatches " + std::to_string(num_minibatches) + " must divide the batch of " + std::to_string(batch_size()) +
        " steps (--envs x --env-steps)");
  }
  if (minibatch_size() < 2) bad("--minibatches " + std::to_string(num_minibatches) + " leaves fewer than 2 samples per minibatch");
  if (update_epochs < 1 || update_epochs > 1000) bad("--epochs " + std::to_string(update_epochs) + " is outside [1, 1000]");
  if (!(lr > 0.0 && lr < 1.0)) bad("--lr must be in (0, 1)");
  if (!(gamma > 0.0 && gamma <= 1.0)) bad("--gamma must be in (0, 1]");
  if (!(gae_lambda >= 0.0 && gae_lambda <= 1.0)) bad("--gae-lambda must be in [0, 1]");
  if (!(clip_coef > 0.0 && clip_coef < 1.0)) bad("--clip must be in (0, 1)");
  if (!(ent_coef >= 0.0 && std::isfinite(ent_coef))) bad("--ent-coef must be >= 0");
  if (!(vf_coef >= 0.0 && std::isfinite(vf_coef))) bad("--vf-coef must be >= 0");
  if (!(max_grad_norm > 0.0 && std::isfinite(max_grad_norm))) bad("--max-grad-norm must be positive");
  if (!(target_kl >= 0.0 && std::isfinite(target_kl))) bad("--target-kl must be >= 0 (0: none)");
  if (!(adam_eps > 0.0)) bad("adam_eps must be positive");
  if (hidden.empty() || hidden.size() > 8) bad("--hidden: give 1 to 8 layer widths");
  for (int h : hidden) {
    if (h < 1 || h > 4096) bad("--hidden: width " + std::to_string(h) + " is outside [1, 4096]");
  }
  if (!(obs_clip > 0.0) || !(reward_clip > 0.0)) bad("observation and reward clips must be positive");
  if (threads < 1 || threads > 64) bad("--threads " + std::to_string(threads) + " is outside [1, 64]");
  if (update_slices < 1 || update_slices > 64 || update_slices > minibatch_size()) {
    bad("update_slices " + std::to_string(update_slices) + " must be in [1, min(64, minibatch size)]");
  }
}

nlohmann::json PpoConfig::ToJson() const {
  return {{"total_steps", total_steps},
          {"num_envs", num_envs},
          {"num_steps", num_steps},
          {"batch_size", batch_size()},
          {"minibatch_size", minibatch_size()},
          {"num_iterations", num_iterations()},
          {"lr", lr},
          {"anneal_lr", anneal_lr},
          {"gamma", gamma},
          {"gae_lambda", gae_lambda},
          {"num_minibatches", num_minibatches},
          {"update_epochs", update_epochs},
          {"norm_adv", norm_adv},
          {"clip_coef", clip_coef},
          {"clip_vloss", clip_vloss},
          {"ent_coef", ent_coef},
          {"vf_coef", vf_coef},
          {"max_grad_norm", max_grad_norm},
          {"target_kl", target_kl},
          {"adam_eps", adam_eps},
          {"hidden", hidden},
          {"activation", "tanh"},
          {"norm_obs", norm_obs},
          {"norm_reward", norm_reward},
          {"obs_clip", obs_clip},
          {"reward_clip", reward_clip},
          {"bootstrap_truncation", bootstrap_truncation},
          {"seed", seed},
          {"update_slices", update_slices}};
}

PpoConfig PpoConfig::CleanRlDiscrete() { return PpoConfig{}; }

PpoConfig PpoConfig::CleanRlContinuous() {
  PpoConfig c;
  c.total_steps = 1000000;
  c.num_envs = 1;
  c.num_steps = 2048;
  c.lr = 3e-4;
  c.num_minibatches = 32;
  c.update_epochs = 10;
  c.ent_coef = 0.0;
  c.norm_obs = true;
  c.norm_reward = true;
  return c;
}

PpoConfig PpoConfig::PaperRacing(bool continuous) {
  PpoConfig c = continuous ? CleanRlContinuous() : CleanRlDiscrete();
  c.total_steps = 1000000;
  c.num_envs = 7;
  c.num_steps = 1000;
  c.num_minibatches = continuous ? 35 : 4;
  return c;
}

// One environment's acting state: everything a rollout of this env touches, so that envs roll
// out in parallel without sharing.
struct PpoTrainer::EnvSlot {
  std::unique_ptr<Env> env;
  Rng rng;
  nn::Matrix<float> x;  // (obs_dim x 1): the next observation, normalized when norm_obs
  nn::Workspace<float> wa, wc;
  ObsNormalizer obs_norm;
  RewardNormalizer reward_norm;
  std::vector<float> draw, clipped, scratch;
  double ep_return = 0.0;
  int ep_length = 0;
  float next_done = 0.0f;
  std::vector<EpisodeRecord> ended;  // this rollout's, in step order (capacity num_steps)
};

// One part of a minibatch: gathered observations, activations, its own gradient.
struct PpoTrainer::Slice {
  nn::Matrix<float> x;
  nn::Workspace<float> wa, wc;
  Eigen::VectorXf grad;
  std::vector<float> scratch;
  double pg = 0, v = 0, ent = 0, kl = 0, old_kl = 0, clipped = 0;
};

PpoTrainer::PpoTrainer(const PpoConfig& config, const EnvFactory& make_env)
    : config_((config.Validate(), config)),
      layout_(PolicyShape{}),
      adam_(0, nn::AdamOptions{}) {
  envs_.reserve(static_cast<std::size_t>(config_.num_envs));
  for (int i = 0; i < config_.num_envs; ++i) {
    auto slot = std::make_unique<EnvSlot>();
    slot->env = make_env(i);
    GTOS_CHECK(slot->env != nullptr, "env factory returned null");
    envs_.push_back(std::move(slot));
  }
  const Env& e0 = *envs_[0]->env;
  shape_ = ShapeFor(config_, e0);
  layout_ = PolicyLayout(shape_);
  space_ = e0.action_space();
  env_description_ = e0.Describe();
  for (const auto& s : envs_) {
    if (s->env->obs_dim() != shape_.obs_dim || s->env->action_space().discrete != space_.discrete ||
        s->env->action_space().head_size() != space_.head_size()) {
      throw Error("ppo: the environments of one run must share observation and action spaces");
    }
  }
  params_ = Eigen::VectorXf::Zero(layout_.size());
  grad_ = Eigen::VectorXf::Zero(layout_.size());
  adam_ = nn::Adam(layout_.size(), nn::AdamOptions{0.9, 0.999, config_.adam_eps, 0.0});
  Rng init(DeriveSeed(config_.seed, kInitStream));
  InitPolicyParams(shape_, layout_, &init, std::span<float>(params_.data(), params_.size()));
  shuffle_rng_ = Rng(DeriveSeed(config_.seed, kShuffleStream));

  const int obs = shape_.obs_dim, head = shape_.head, steps = config_.num_steps, n_envs = config_.num_envs;
  const auto n = static_cast<std::size_t>(config_.batch_size());
  obs_.resize(obs, static_cast<Eigen::Index>(n));
  if (!space_.discrete) actions_.resize(head, static_cast<Eigen::Index>(n));
  action_index_.assign(n, 0);
  logp_.assign(n, 0.0f);
  values_.assign(n, 0.0f);
  rewards_.assign(n, 0.0f);
  dones_.assign(n, 0.0f);
  adv_.assign(n, 0.0f);
  returns_.assign(n, 0.0f);
  next_value_.assign(static_cast<std::size_t>(n_envs), 0.0f);
  next_done_.assign(static_cast<std::size_t>(n_envs), 0.0f);
  perm_.resize(n);
  for (std::size_t i = 0; i < n; ++i) perm_[i] = static_cast<int>(i);

  for (int i = 0; i < n_envs; ++i) {
    EnvSlot& s = *envs_[static_cast<std::size_t>(i)];
    s.rng = Rng(DeriveSeed(config_.seed, kActionStream + static_cast<std::uint64_t>(i)));
    s.x.resize(obs, 1);
    s.wa = nn::Workspace<float>(layout_.actor_spec(), 1);
    s.wc = nn::Workspace<float>(layout_.critic_spec(), 1);
    s.obs_norm = ObsNormalizer(obs, config_.obs_clip);
    s.reward_norm = RewardNormalizer(config_.gamma, config_.reward_clip);
    s.draw.assign(static_cast<std::size_t>(head), 0.0f);
    s.clipped.assign(static_cast<std::size_t>(head), 0.0f);
    s.scratch.assign(static_cast<std::size_t>(head), 0.0f);
    s.ended.reserve(static_cast<std::size_t>(steps));
    s.env->Seed(DeriveSeed(config_.seed, kEnvStream + static_cast<std::uint64_t>(i)));
    std::span<float> o(s.x.data(), static_cast<std::size_t>(obs));
    s.env->Reset(o);
    if (config_.norm_obs) s.obs_norm.UpdateAndApply(o);
  }

  const auto m = static_cast<int>(config_.minibatch_size());
  const int per_slice = (m + config_.update_slices - 1) / config_.update_slices;
  for (int i = 0; i < config_.update_slices; ++i) {
    auto sl = std::make_unique<Slice>();
    sl->x.resize(obs, per_slice);
    sl->wa = nn::Workspace<float>(layout_.actor_spec(), per_slice);
    sl->wc = nn::Workspace<float>(layout_.critic_spec(), per_slice);
    sl->grad = Eigen::VectorXf::Zero(layout_.size());
    sl->scratch.assign(static_cast<std::size_t>(head), 0.0f);
    slices_.push_back(std::move(sl));
  }
  workers_ = std::make_unique<nn::SliceWorkers>(config_.threads);
}

PpoTrainer::~PpoTrainer() = default;

Env& PpoTrainer::env(int i) { return *envs_[static_cast<std::size_t>(i)]->env; }

void PpoTrainer::CollectEnv(int e) {
  EnvSlot& s = *envs_[static_cast<std::size_t>(e)];
  s.ended.clear();
  const int envs = config_.num_envs, obs_dim = shape_.obs_dim, head = shape_.head;
  const float* actor = params_.data() + layout_.actor_offset();
  const float* critic = params_.data() + layout_.critic_offset();
  const float* log_std = params_.data() + layout_.log_std_offset();
  const std::span<float> o(s.x.data(), static_cast<std::size_t>(obs_dim));
  const bool discrete = space_.discrete;
  for (int t = 0; t < config_.num_steps; ++t) {
    const std::size_t i = static_cast<std::size_t>(t) * envs + e;
    const auto col = static_cast<Eigen::Index>(i);
    obs_.col(col) = s.x.col(0);
    dones_[i] = s.next_done;
    nn::ForwardChunk<float>(layout_.actor_spec(), layout_.actor(), actor, s.x, 0, 1, &s.wa);
    nn::ForwardChunk<float>(layout_.critic_spec(), layout_.critic(), critic, s.x, 0, 1, &s.wc);
    values_[i] = s.wc.act.back()(0, 0);
    int index = 0;
    logp_[i] = SampleAction(shape_.kind, s.wa.act.back().data(), log_std, head, &s.rng, &index, s.draw.data(),
                            s.scratch.data());
    if (discrete) {
      action_index_[i] = index;
    } else {
      for (int k = 0; k < head; ++k) {
        const auto kk = static_cast<std::size_t>(k);
        actions_(k, col) = s.draw[kk];
        s.clipped[kk] = std::clamp(s.draw[kk], space_.low[kk], space_.high[kk]);
      }
    }
    const StepResult r = s.env->Step(index, discrete ? std::span<const float>() : std::span<const float>(s.clipped), o);
    s.ep_return += r.reward;
    ++s.ep_length;
    double reward = r.reward;
    if (config_.norm_reward) reward = s.reward_norm.Apply(reward, r.terminated);
    const bool done = r.terminated || r.truncated;
    if (done) {
      if (config_.norm_obs) s.obs_norm.UpdateAndApply(o);  // the final observation passes the wrapper too
      if (config_.bootstrap_truncation && r.truncated && !r.terminated) {
        nn::ForwardChunk<float>(layout_.critic_spec(), layout_.critic(), critic, s.x, 0, 1, &s.wc);
        reward += config_.gamma * static_cast<double>(s.wc.act.back()(0, 0));
      }
      EpisodeRecord rec;
      rec.global_step = static_cast<std::int64_t>(iteration_) * config_.batch_size() + static_cast<std::int64_t>(t + 1) * envs;
      rec.ret = s.ep_return;
      rec.length = s.ep_length;
      rec.env = e;
      s.ended.push_back(rec);
      s.ep_return = 0.0;
      s.ep_length = 0;
      s.env->Reset(o);
    }
    if (config_.norm_obs) s.obs_norm.UpdateAndApply(o);
    rewards_[i] = static_cast<float>(reward);
    s.next_done = done ? 1.0f : 0.0f;
  }
  nn::ForwardChunk<float>(layout_.critic_spec(), layout_.critic(), critic, s.x, 0, 1, &s.wc);
  next_value_[static_cast<std::size_t>(e)] = s.wc.act.back()(0, 0);
  next_done_[static_cast<std::size_t>(e)] = s.next_done;
}

void PpoTrainer::Collect() {
  auto body = [this](int e) { CollectEnv(e); };
  workers_->Run(config_.num_envs, body);
  global_step_ += config_.batch_size();
}

void PpoTrainer::Advantages() {
  ComputeGae(rewards_, values_, dones_, next_value_, next_done_, config_.num_steps, config_.num_envs, config_.gamma,
             config_.gae_lambda, adv_, returns_);
}

void PpoTrainer::UpdateSlice(int si, const int* idx, int count, double inv_m, float adv_mean, float adv_denom) {
  Slice& sl = *slices_[static_cast<std::size_t>(si)];
  sl.grad.setZero();
  sl.pg = sl.v = sl.ent = sl.kl = sl.old_kl = sl.clipped = 0.0;
  if (count == 0) return;
  for (int j = 0; j < count; ++j) sl.x.col(j) = obs_.col(idx[j]);
  const float* actor = params_.data() + layout_.actor_offset();
  const float* critic = params_.data() + layout_.critic_offset();
  nn::ForwardChunk<float>(layout_.actor_spec(), layout_.actor(), actor, sl.x, 0, count, &sl.wa);
  nn::ForwardChunk<float>(layout_.critic_spec(), layout_.critic(), critic, sl.x, 0, count, &sl.wc);
  nn::Matrix<float>& head = sl.wa.act.back();
  nn::Matrix<float>& value = sl.wc.act.back();
  const PpoLossCoefs coefs{config_.clip_coef, config_.vf_coef, config_.ent_coef, config_.clip_vloss};
  const auto w = static_cast<float>(inv_m);
  const int n = shape_.head;
  const float* log_std = params_.data() + layout_.log_std_offset();
  float* d_log_std = sl.grad.data() + layout_.log_std_offset();
  for (int j = 0; j < count; ++j) {
    const auto i = static_cast<std::size_t>(idx[j]);
    const float adv = config_.norm_adv ? (adv_[i] - adv_mean) / adv_denom : adv_[i];
    SampleTerms t;
    if (space_.discrete) {
      t = DiscreteSampleLoss<float>(head.col(j).data(), n, action_index_[i], logp_[i], adv, &value(0, j), returns_[i],
                                    values_[i], coefs, w, sl.scratch.data());
    } else {
      t = GaussianSampleLoss<float>(head.col(j).data(), log_std, d_log_std, n, actions_.col(static_cast<Eigen::Index>(i)).data(),
                                    logp_[i], adv, &value(0, j), returns_[i], values_[i], coefs, w);
    }
    sl.pg += t.pg;
    sl.v += t.v;
    sl.ent += t.entropy;
    sl.old_kl += -t.logratio;
    sl.kl += (t.ratio - 1.0) - t.logratio;
    sl.clipped += std::fabs(t.ratio - 1.0) > config_.clip_coef ? 1.0 : 0.0;
  }
  nn::BackwardChunk<float>(layout_.actor_spec(), layout_.actor(), actor, sl.x, 0, count, sl.grad.data() + layout_.actor_offset(),
                           &sl.wa);
  nn::BackwardChunk<float>(layout_.critic_spec(), layout_.critic(), critic, sl.x, 0, count,
                           sl.grad.data() + layout_.critic_offset(), &sl.wc);
}

void PpoTrainer::Update(double lr, IterationStats* stats) {
  const auto n = static_cast<int>(config_.batch_size());
  const auto m = static_cast<int>(config_.minibatch_size());
  const int parts = config_.update_slices;
  sum_pg_ = sum_v_ = sum_ent_ = sum_kl_ = sum_old_kl_ = sum_clip_ = sum_gn_ = 0.0;
  int minibatches = 0, epochs_run = 0;
  for (int epoch = 0; epoch < config_.update_epochs; ++epoch) {
    // Fisher-Yates on the previous epoch's order (np.random.shuffle of one index array).
    for (int i = n - 1; i > 0; --i) {
      const auto j = static_cast<int>(shuffle_rng_.UniformInt(static_cast<std::uint64_t>(i) + 1));
      std::swap(perm_[static_cast<std::size_t>(i)], perm_[static_cast<std::size_t>(j)]);
    }
    double last_kl = 0.0;
    for (int start = 0; start < n; start += m) {
      const int* idx = perm_.data() + start;
      float mean = 0.0f, denom = 1.0f;
      if (config_.norm_adv) {
        double sum = 0.0;
        for (int j = 0; j < m; ++j) sum += adv_[static_cast<std::size_t>(idx[j])];
        const double mu = sum / m;
        double sq = 0.0;
        for (int j = 0; j < m; ++j) {
          const double d = adv_[static_cast<std::size_t>(idx[j])] - mu;
          sq += d * d;
        }
        mean = static_cast<float>(mu);
        denom = static_cast<float>(std::sqrt(sq / (m - 1))) + 1e-8f;  // torch .std(): unbiased
      }
      const double inv_m = 1.0 / m;
      auto body = [&](int s) {
        const int b = m * s / parts, e = m * (s + 1) / parts;
        UpdateSlice(s, idx + b, e - b, inv_m, mean, denom);
      };
      workers_->Run(parts, body);
      grad_ = slices_[0]->grad;
      double pg = slices_[0]->pg, v = slices_[0]->v, ent = slices_[0]->ent, kl = slices_[0]->kl, old_kl = slices_[0]->old_kl,
             clip = slices_[0]->clipped;
      for (int s = 1; s < parts; ++s) {
        const Slice& sl = *slices_[static_cast<std::size_t>(s)];
        grad_ += sl.grad;
        pg += sl.pg;
        v += sl.v;
        ent += sl.ent;
        kl += sl.kl;
        old_kl += sl.old_kl;
        clip += sl.clipped;
      }
      sum_gn_ += nn::ClipGradNorm(std::span<float>(grad_.data(), grad_.size()), config_.max_grad_norm);
      adam_.Step(std::span<float>(params_.data(), params_.size()), std::span<const float>(grad_.data(), grad_.size()), lr);
      sum_pg_ += pg / m;
      sum_v_ += v / m;
      sum_ent_ += ent / m;
      sum_kl_ += kl / m;
      sum_old_kl_ += old_kl / m;
      sum_clip_ += clip / m;
      last_kl = kl / m;
      ++minibatches;
    }
    ++epochs_run;
    if (config_.target_kl > 0.0 && last_kl > config_.target_kl) break;
  }
  if (stats != nullptr) {
    const double k = std::max(1, minibatches);
    stats->lr = lr;
    stats->pg_loss = sum_pg_ / k;
    stats->v_loss = sum_v_ / k;
    stats->entropy = sum_ent_ / k;
    stats->approx_kl = sum_kl_ / k;
    stats->old_approx_kl = sum_old_kl_ / k;
    stats->clipfrac = sum_clip_ / k;
    stats->grad_norm = sum_gn_ / k;
    stats->epochs_run = epochs_run;
    // 1 − Var(returns − values) / Var(returns) over the batch (population variances).
    double mr = 0, md = 0;
    for (int i = 0; i < n; ++i) {
      mr += returns_[static_cast<std::size_t>(i)];
      md += returns_[static_cast<std::size_t>(i)] - values_[static_cast<std::size_t>(i)];
    }
    mr /= n;
    md /= n;
    double vr = 0, vd = 0;
    for (int i = 0; i < n; ++i) {
      const double r = returns_[static_cast<std::size_t>(i)], d = r - values_[static_cast<std::size_t>(i)];
      vr += (r - mr) * (r - mr);
      vd += (d - md) * (d - md);
    }
    stats->explained_variance = vr == 0.0 ? std::nan("") : 1.0 - vd / vr;
  }
}

IterationStats PpoTrainer::Iterate() {
  GTOS_CHECK(!done(), "training is complete");
  IterationStats st;
  st.iteration = iteration_ + 1;
  const double frac = config_.anneal_lr ? 1.0 - (st.iteration - 1.0) / config_.num_iterations() : 1.0;
  const double lr = frac * config_.lr;
  const auto t0 = std::chrono::steady_clock::now();
  Collect();
  const auto t1 = std::chrono::steady_clock::now();
  Advantages();
  Update(lr, &st);
  const auto t2 = std::chrono::steady_clock::now();
  // Episodes in CleanRL's order: by step, then env.
  std::vector<std::size_t> cursor(envs_.size(), 0);
  for (int t = 0; t < config_.num_steps; ++t) {
    const std::int64_t gs = static_cast<std::int64_t>(iteration_) * config_.batch_size() +
                            static_cast<std::int64_t>(t + 1) * config_.num_envs;
    for (std::size_t e = 0; e < envs_.size(); ++e) {
      const auto& ended = envs_[e]->ended;
      if (cursor[e] < ended.size() && ended[cursor[e]].global_step == gs) episodes_.push_back(ended[cursor[e]++]);
    }
  }
  ++iteration_;
  st.global_step = global_step_;
  st.rollout_s = Seconds(t0, t1);
  st.update_s = Seconds(t1, t2);
  return st;
}

PolicyModel PpoTrainer::Snapshot() const {
  PolicyModel m;
  m.shape = shape_;
  m.params = params_;
  m.normalize_obs = config_.norm_obs;
  m.obs_clip = static_cast<float>(config_.obs_clip);
  if (config_.norm_obs) {
    RunningMeanStd pooled = envs_[0]->obs_norm.stats();
    for (std::size_t e = 1; e < envs_.size(); ++e) pooled.Merge(envs_[e]->obs_norm.stats());
    m.obs_mean.resize(shape_.obs_dim);
    m.obs_scale.resize(shape_.obs_dim);
    for (int i = 0; i < shape_.obs_dim; ++i) {
      const auto k = static_cast<std::size_t>(i);
      m.obs_mean[i] = static_cast<float>(pooled.mean[k]);
      m.obs_scale[i] = static_cast<float>(std::sqrt(pooled.var[k] + kNormEpsilon));
    }
  }
  if (!space_.discrete) {
    m.action_low = space_.low;
    m.action_high = space_.high;
  }
  m.env = env_description_;
  m.training = {{"algorithm", "ppo"}, {"config", config_.ToJson()}, {"iterations", iteration_}, {"global_step", global_step_}};
  return m;
}

void TrainPpo(PpoTrainer* trainer, const IterationCallback& on_iteration) {
  while (!trainer->done()) {
    const IterationStats st = trainer->Iterate();
    if (on_iteration) on_iteration(*trainer, st);
  }
}

}  // namespace gtos::rl
