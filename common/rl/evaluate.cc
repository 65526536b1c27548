#include "common/rl/evaluate.h"

#include <algorithm>
#include <cmath>

#include "common/core/error.h"

namespace gtos::rl {

nlohmann::json TrialSummary::ToJson() const {
  return {{"trials", trials},
          {"successes", successes},
          {"success_rate", success_rate},
          {"race_time_mean_s", successes > 0 ? nlohmann::json(time_mean) : nlohmann::json(nullptr)},
          {"race_time_sd_s", successes > 0 ? nlohmann::json(time_sd) : nlohmann::json(nullptr)}};
}

CarStart TrialStart(const TrackModel& track, const RacingEnvConfig& config, std::uint64_t seed, int trial) {
  const RacingEnv env(track, config);
  Rng rng(DeriveSeed(seed, static_cast<std::uint64_t>(trial)));
  return env.DrawStart(&rng);
}

RacingEnvConfig PolicyRacingConfig(const PolicyModel& policy, const std::string& where, int laps, double time_limit) {
  RacingEnvConfig c = RacingEnvConfig::FromJson(policy.env, where);
  if (laps > 0) c.laps = laps;
  if (time_limit > 0.0) c.time_limit = time_limit;
  c.Validate();
  const bool discrete = c.mode == RacingMode::kDiscrete;
  if (discrete != (policy.shape.kind == PolicyKind::kDiscrete) || policy.shape.obs_dim != c.beams ||
      policy.shape.head != (discrete ? static_cast<int>(c.discrete_steer.size()) : 2)) {
    throw Error(where + ": the policy's shape does not match its environment description (corrupt file?)");
  }
  return c;
}

TrialResult RunPolicyEpisode(RacingEnv* env_ptr, PolicyRunner* runner_ptr, const CarStart& start, std::uint64_t noise_seed,
                             bool deterministic, Rng* rng, int record_every) {
  RacingEnv& env = *env_ptr;
  PolicyRunner& runner = *runner_ptr;
  const PolicyModel& policy = runner.model();
  GTOS_CHECK(policy.shape.obs_dim == env.obs_dim(), "policy and env observation sizes differ");
  std::vector<float> obs(static_cast<std::size_t>(env.obs_dim())), act(static_cast<std::size_t>(policy.shape.head));
  env.ResetAt(start, noise_seed, obs);
  TrialResult r;
  r.start = start;
  std::span<float> values = policy.shape.kind == PolicyKind::kContinuous ? std::span<float>(act) : std::span<float>();
  for (std::int64_t k = 0;; ++k) {
    int index = 0;
    runner.Act(obs, deterministic, rng, &index, values);
    const StepResult s = env.Step(index, values, obs);
    if (record_every > 0 && k % record_every == 0) {
      const VehicleState& x = env.world().state().cars[0].x;
      r.path_x.push_back(x[kX]);
      r.path_y.push_back(x[kY]);
      r.path_v.push_back(x[kV]);
    }
    if (s.terminated || s.truncated) break;
  }
  const RacingEpisodeInfo& info = env.info();
  r.collision = info.collision;
  r.collision_kind = info.collision_kind;
  r.diverged = info.diverged;
  r.timed_out = info.timed_out;
  r.laps_completed = info.laps;
  for (int i = 0; i < std::min(info.laps, kMaxLaps); ++i) r.lap_times.push_back(info.lap_times[static_cast<std::size_t>(i)]);
  r.success = info.finished && !info.collision;
  r.race_time = r.success ? info.race_time : 0.0;
  r.sim_time = info.time;
  r.progress = info.progress;
  r.max_speed = info.max_speed;
  return r;
}

std::vector<TrialResult> RunPolicyTrials(const TrackModel& track, const PolicyModel& policy, const TrialOptions& o,
                                         const std::string& where) {
  if (o.trials < 1 || o.trials > 100000) throw Error("trials: --trials must be in [1, 100000]");
  const RacingEnvConfig config = PolicyRacingConfig(policy, where, o.laps, o.time_limit);
  std::vector<TrialResult> out;
  RacingEnv env(track, config);
  PolicyRunner runner(policy);
  for (int i = 0; i < o.trials; ++i) {
    Rng rng(DeriveSeed(o.seed, static_cast<std::uint64_t>(i)));
    const CarStart start = env.DrawStart(&rng);
    const std::uint64_t noise = rng.NextU64();
    TrialResult r = RunPolicyEpisode(&env, &runner, start, noise, o.deterministic, &rng, o.record_every);
    r.trial = i;
    out.push_back(std::move(r));
  }
  return out;
}

TrialSummary Summarize(const std::vector<TrialResult>& trials) {
  TrialSummary s;
  s.trials = static_cast<int>(trials.size());
  double sum = 0.0;
  for (const TrialResult& t : trials) {
    if (!t.success) continue;
    ++s.successes;
    sum += t.race_time;
  }
  s.success_rate = s.trials > 0 ? static_cast<double>(s.successes) / s.trials : 0.0;
  if (s.successes > 0) {
    s.time_mean = sum / s.successes;
    double sq = 0.0;
    for (const TrialResult& t : trials) {
      if (t.success) sq += (t.race_time - s.time_mean) * (t.race_time - s.time_mean);
    }
    s.time_sd = s.successes > 1 ? std::sqrt(sq / (s.successes - 1)) : 0.0;
  }
  return s;
}

}  // namespace gtos::rl
