#include "common/tasks/single_task.h"

#include <cmath>
#include <memory>

#include "common/core/error.h"
#include "common/io/json_file.h"
#include "common/core/random.h"
#include "common/jobs/runtime.h"
#include "common/objective/race_world.h"
#include "common/planner/frenet_planner.h"
#include "common/rl/evaluate.h"
#include "common/rl/policy_file.h"
#include "common/tasks/register.h"

namespace gtos::tasks {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr std::uint32_t kMaxTrials = 100000;

json TrialJson(const SingleTrial& t) {
  return {{"trial", t.trial},         {"success", t.success},   {"collision", t.collision},
          {"timed_out", t.timed_out}, {"laps", t.laps_completed}, {"race_time_s", t.race_time},
          {"progress_m", t.progress}, {"start", {t.start_x, t.start_y, t.start_yaw}}};
}

template <class T>
T Get(const json& j, const char* key, const char* what) {
  if (!j.is_object() || !j.contains(key)) throw Error(std::string("single result: missing '") + key + "' in " + what);
  try {
    return j.at(key).get<T>();
  } catch (const json::exception&) {
    throw Error(std::string("single result: '") + key + "' in " + what + " has the wrong type");
  }
}

double Finite(double x, const char* key) {
  if (!std::isfinite(x)) throw Error(std::string("single result: '") + key + "' is not finite");
  return x;
}

struct Agent {
  SingleAgent spec;
  rl::PolicyModel policy;  // ppo
};

struct TrackWorld {
  std::unique_ptr<objective::RaceWorld> world;
  std::unique_ptr<rl::RacingEnv> env;  // the trials' start distribution (DrawStart only)
  std::unique_ptr<FrenetPlanner> frenet;
  RaceLine frenet_line;
};

class SingleContext;

class SingleRunner : public jobs::TaskRunner {
 public:
  explicit SingleRunner(const SingleContext* c) : c_(c) {}
  std::string Run(std::string_view payload) override;

 private:
  const SingleContext* c_;
};

class SingleContext : public jobs::JobContext {
 public:
  SingleContext(const json& j, const jobs::AssetLocator& assets, const fs::path& lut) {
    trials_ = Int(j, "trials", 1, kMaxTrials);
    laps_ = Int(j, "laps", 1, 16);
    if (!j.contains("seed") || !j["seed"].is_number_unsigned()) throw Error("single job spec: 'seed' must be an unsigned integer");
    seed_ = j["seed"].get<std::uint64_t>();
    if (!j.contains("tracks") || !j["tracks"].is_array() || j["tracks"].empty() || j["tracks"].size() > 16) {
      throw Error("single job spec: 'tracks' must list 1..16 track asset folders");
    }
    for (const json& t : j["tracks"]) {
      if (!t.is_string()) throw Error("single job spec: a track is not a string");
      TrackWorld w;
      w.world = std::make_unique<objective::RaceWorld>(assets.Dir(t.get<std::string>()), lut);
      rl::RacingEnvConfig env;
      env.laps = laps_;
      w.env = std::make_unique<rl::RacingEnv>(w.world->track, env, w.world->vehicle);
      w.frenet_line = FrenetLine(w.world->track, w.world->vehicle);
      w.frenet = std::make_unique<FrenetPlanner>(w.world->track, w.frenet_line, w.world->vehicle, FrenetConfig{});
      tracks_.push_back(std::move(w));
    }
    if (!j.contains("agents") || !j["agents"].is_array() || j["agents"].empty() || j["agents"].size() > 1000) {
      throw Error("single job spec: 'agents' must list 1..1000 agents");
    }
    for (const json& a : j["agents"]) {
      Agent ag;
      if (!a.is_object() || !a.contains("kind") || !a["kind"].is_string() || !a.contains("name") || !a["name"].is_string()) {
        throw Error("single job spec: an agent needs string 'name' and 'kind'");
      }
      ag.spec.name = a["name"].get<std::string>();
      ag.spec.kind = a["kind"].get<std::string>();
      if (ag.spec.kind == "lattice") {
        if (!a.contains("theta") || !a["theta"].is_array() || a["theta"].size() != AgentParams::kDim) {
          throw Error("single job spec: lattice agent '" + ag.spec.name + "' needs 'theta' (8 numbers)");
        }
        for (int i = 0; i < AgentParams::kDim; ++i) {
          if (!a["theta"][static_cast<std::size_t>(i)].is_number()) throw Error("single job spec: theta is not numeric");
          ag.spec.theta.theta[static_cast<std::size_t>(i)] = a["theta"][static_cast<std::size_t>(i)].get<double>();
        }
        ag.spec.theta.Validate("single job spec: agent '" + ag.spec.name + "'");
      } else if (ag.spec.kind == "ppo") {
        if (!a.contains("policy") || !a["policy"].is_string()) throw Error("single job spec: ppo agent needs 'policy'");
        ag.spec.policy = a["policy"].get<std::string>();
        ag.policy = rl::LoadPolicy(assets.File(ag.spec.policy));
      } else if (ag.spec.kind != "frenet") {
        throw Error("single job spec: agent kind '" + ag.spec.kind + "' (known: lattice, ppo, frenet)");
      }
      agents_.push_back(std::move(ag));
    }
  }
  std::unique_ptr<jobs::TaskRunner> NewRunner() const override { return std::make_unique<SingleRunner>(this); }

  SingleResult RunTask(std::uint32_t index) const {
    const std::size_t nt = tracks_.size();
    if (index >= agents_.size() * nt) throw Error("single task " + std::to_string(index) + ": out of range");
    SingleResult out;
    out.agent = static_cast<int>(index / nt);
    out.track = static_cast<int>(index % nt);
    const Agent& a = agents_[static_cast<std::size_t>(out.agent)];
    const TrackWorld& tw = tracks_[static_cast<std::size_t>(out.track)];
    const TrackModel& track = tw.world->track;
    if (a.spec.kind == "ppo") {
      rl::TrialOptions o;
      o.trials = trials_;
      o.seed = seed_;
      o.laps = laps_;
      for (const rl::TrialResult& r : rl::RunPolicyTrials(track, a.policy, o, a.spec.name)) {
        SingleTrial t;
        t.trial = r.trial;
        t.success = r.success;
        t.collision = r.collision;
        t.timed_out = r.timed_out;
        t.laps_completed = r.laps_completed;
        t.race_time = r.success ? r.race_time : 0.0;
        t.progress = r.progress;
        t.start_x = r.start.x;
        t.start_y = r.start.y;
        t.start_yaw = r.start.yaw;
        out.trials.push_back(t);
      }
      return out;
    }
    const rl::RacingEnvConfig& env = tw.env->config();
    Race race = tw.world->NewRace();
    for (int i = 0; i < trials_; ++i) {
      // Exactly as rl::RunPolicyTrials draws them: the start, then the LiDAR noise seed.
      Rng rng(DeriveSeed(seed_, static_cast<std::uint64_t>(i)));
      const CarStart start = tw.env->DrawStart(&rng);
      const std::uint64_t noise = rng.NextU64();
      const RaceSnapshot snap = race.Start(std::span<const CarStart>(&start, 1), noise);
      RolloutConfig cfg;
      cfg.duration = env.TimeLimit(track);
      cfg.stop_after_laps = laps_;
      cfg.lidar_hz = 0.5;  // f_res is not scored here
      if (a.spec.kind == "frenet") cfg.frenet[0] = tw.frenet.get();
      const RolloutResult r = race.Run(snap, std::span<const AgentParams>(&a.spec.theta, 1), cfg);
      SingleTrial t;
      t.trial = i;
      t.collision = r.cars[0].collision;
      t.laps_completed = static_cast<int>(r.cars[0].lap_times.size());
      t.success = !t.collision && t.laps_completed >= laps_;
      t.timed_out = !t.collision && !t.success;
      if (t.success) {
        for (double lt : r.cars[0].lap_times) t.race_time += lt;
      }
      t.progress = r.cars[0].progress;
      t.start_x = start.x;
      t.start_y = start.y;
      t.start_yaw = start.yaw;
      out.trials.push_back(t);
    }
    return out;
  }

 private:
  static int Int(const json& j, const char* key, std::uint32_t lo, std::uint32_t hi) {
    if (!j.contains(key) || !j[key].is_number_integer() || j[key].get<long long>() < lo || j[key].get<long long>() > hi) {
      throw Error(std::string("single job spec: '") + key + "' must be an integer in [" + std::to_string(lo) + ", " +
                  std::to_string(hi) + "]");
    }
    return j[key].get<int>();
  }

  int trials_ = 0, laps_ = 0;
  std::uint64_t seed_ = 0;
  std::vector<TrackWorld> tracks_;
  std::vector<Agent> agents_;
};

std::string SingleRunner::Run(std::string_view payload) {
  return EncodeSingleResult(c_->RunTask(jobs::DecodeTaskIndex(payload)));
}

std::unique_ptr<jobs::JobContext> MakeContext(const std::string& spec, const jobs::AssetLocator& assets,
                                              const jobs::JobEnvironment& env) {
  const json j = json::parse(spec, nullptr, false);
  if (j.is_discarded() || !j.is_object()) throw Error("single job spec: not a JSON object");
  return std::make_unique<SingleContext>(j, assets, env.lut_path);
}

}  // namespace

std::string EncodeSingleResult(const SingleResult& r) {
  json trials = json::array();
  for (const SingleTrial& t : r.trials) trials.push_back(TrialJson(t));
  return json{{"agent", r.agent}, {"track", r.track}, {"trials", trials}}.dump();
}

SingleResult DecodeSingleResult(std::string_view bytes) {
  const json j = io::ParseJsonStrict(bytes, "single result");  // depth-limited (from the bus)
  if (!j.is_object()) throw Error("single result: not a JSON object");
  SingleResult r;
  r.agent = Get<int>(j, "agent", "the result");
  r.track = Get<int>(j, "track", "the result");
  if (r.agent < 0 || r.track < 0) throw Error("single result: negative agent or track index");
  const json trials = Get<json>(j, "trials", "the result");
  if (!trials.is_array() || trials.size() > kMaxTrials) throw Error("single result: 'trials' is not a list of trials");
  for (const json& tj : trials) {
    SingleTrial t;
    t.trial = Get<int>(tj, "trial", "a trial");
    t.success = Get<bool>(tj, "success", "a trial");
    t.collision = Get<bool>(tj, "collision", "a trial");
    t.timed_out = Get<bool>(tj, "timed_out", "a trial");
    t.laps_completed = Get<int>(tj, "laps", "a trial");
    t.race_time = Finite(Get<double>(tj, "race_time_s", "a trial"), "race_time_s");
    t.progress = Finite(Get<double>(tj, "progress_m", "a trial"), "progress_m");
    const json s = Get<json>(tj, "start", "a trial");
    if (!s.is_array() || s.size() != 3 || !s[0].is_number() || !s[1].is_number() || !s[2].is_number()) {
      throw Error("single result: 'start' must be [x, y, yaw]");
    }
    t.start_x = Finite(s[0].get<double>(), "start");
    t.start_y = Finite(s[1].get<double>(), "start");
    t.start_yaw = Finite(s[2].get<double>(), "start");
    if (t.success && (t.collision || !(t.race_time > 0.0))) throw Error("single result: a success with a collision or no time");
    r.trials.push_back(t);
  }
  return r;
}

json SingleAgentsJson(const std::vector<SingleAgent>& agents) {
  json out = json::array();
  for (const SingleAgent& a : agents) {
    json j = {{"name", a.name}, {"kind", a.kind}};
    if (a.kind == "lattice") j["theta"] = a.theta.theta;
    if (a.kind == "ppo") j["policy"] = a.policy;
    out.push_back(j);
  }
  return out;
}

GTOS_TASK_KINDS(single) {
  jobs::RegisterTaskKind(
      {kKindSingleTrials, "worker", MakeContext, [](std::string_view r) { (void)DecodeSingleResult(r); }});
}

}  // namespace gtos::tasks
