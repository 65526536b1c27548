#include "common/rl/racing_env.h"

#include <algorithm>
#include <cmath>

#include "common/control/solo_laps.h"
#include "common/core/error.h"
#include "common/sim/collision.h"

namespace gtos::rl {
namespace {

constexpr double kMinStartMargin = 0.1;  // m between the footprint and a wall
constexpr int kStartDraws = 100;

WorldOptions WorldFor(const RacingEnvConfig& c) {
  WorldOptions w;
  w.dt = c.world_dt;
  w.lidar.beams = c.beams;
  w.lidar.fov = c.fov;
  w.lidar.max_range = c.max_range;
  w.lidar.noise_std = c.noise_std;
  return w;
}

// The single-track model spinning up (yaw rate or slip beyond anything a car survives): see
// racing_env.h.
bool Diverged(const VehicleState& x) {
  for (double v : x) {
    if (!std::isfinite(v)) return true;
  }
  return std::fabs(x[kPsiDot]) > 50.0 || std::fabs(x[kBeta]) > 3.0;
}

}  // namespace

const char* RacingModeName(RacingMode m) { return m == RacingMode::kContinuous ? "continuous" : "discrete"; }

RacingMode ParseRacingMode(const std::string& name, const std::string& where) {
  if (name == "continuous") return RacingMode::kContinuous;
  if (name == "discrete") return RacingMode::kDiscrete;
  throw Error(where + ": unknown mode '" + name + "' (known: continuous, discrete)");
}

void RacingEnvConfig::Validate() const {
  auto bad = [](const std::string& what) { throw Error("racing env: " + what); };
  if (beams < 2 || beams > 4096) bad("'beams' must be in [2, 4096]");
  if (!(fov > 0.0 && fov <= 2.0 * 3.14159265358979323846)) bad("'fov' must be in (0, 2 pi]");
  if (!(max_range > 0.0 && max_range <= 100.0)) bad("'max_range' must be in (0, 100] m");
  if (!(noise_std >= 0.0 && noise_std < 1.0)) bad("'noise_std' must be in [0, 1) m");
  if (!(world_dt > 0.0 && world_dt <= 0.1)) bad("'world_dt' must be in (0, 0.1] s");
  if (action_repeat < 1 || action_repeat > 100) bad("'action_repeat' must be in [1, 100]");
  if (laps < 1 || laps > kMaxLaps) bad("'laps' must be in [1, " + std::to_string(kMaxLaps) + "]");
  if (!(time_limit >= 0.0 && std::isfinite(time_limit))) bad("'time_limit' must be >= 0 s (0: automatic)");
  if (!std::isfinite(step_reward) || !std::isfinite(finish_reward) || !(lap_time_penalty >= 0.0)) {
    bad("rewards must be finite and 'lap_time_penalty' >= 0");
  }
  if (discrete_steer.size() < 2 || discrete_steer.size() > 64) bad("'discrete_steer' needs 2 to 64 angles");
  for (double s : discrete_steer) {
    if (!(std::fabs(s) <= 1.0)) bad("'discrete_steer' angles must be within ±1 rad");
  }
  if (!(discrete_speed >= -20.0 && discrete_speed <= 30.0)) bad("'discrete_speed' must be in [-20, 30] m/s");
  if (!(speed_min >= 0.0 && speed_min < speed_max && speed_max <= 30.0)) bad("speeds: need 0 <= 'speed_min' < 'speed_max' <= 30 m/s");
  if (!(start_s_range >= 0.0 && start_d_range >= 0.0 && start_yaw_range >= 0.0 && std::isfinite(start_s)) ||
      start_d_range > 1.0 || start_yaw_range > 1.0) {
    bad("start ranges must be >= 0 ('start_d_range' <= 1 m, 'start_yaw_range' <= 1 rad)");
  }
  if (!(start_clearance >= 0.0 && start_clearance <= 1.0)) bad("'start_clearance' must be in [0, 1] m");
}

nlohmann::json RacingEnvConfig::ToJson() const {
  return {{"env", "f1tenth_racing"},
          {"mode", RacingModeName(mode)},
          {"beams", beams},
          {"fov", fov},
          {"max_range", max_range},
          {"noise_std", noise_std},
          {"world_dt", world_dt},
          {"action_repeat", action_repeat},
          {"laps", laps},
          {"time_limit", time_limit},
          {"step_reward", step_reward},
          {"finish_reward", finish_reward},
          {"lap_time_penalty", lap_time_penalty},
          {"discrete_steer", discrete_steer},
          {"discrete_speed", discrete_speed},
          {"speed_min", speed_min},
          {"speed_max", speed_max},
          {"start_s", start_s},
          {"start_s_range", start_s_range},
          {"start_d_range", start_d_range},
          {"start_yaw_range", start_yaw_range},
          {"start_clearance", start_clearance}};
}

RacingEnvConfig RacingEnvConfig::FromJson(const nlohmann::json& j, const std::string& where) {
  if (!j.is_object() || j.value("env", std::string()) != "f1tenth_racing") {
    throw Error(where + ": not a racing policy (its environment is " + (j.is_object() ? j.value("env", std::string("?")) : "?") +
                "); gtos sim --policy drives policies trained with gtos-trainer ppo --track");
  }
  RacingEnvConfig c;
  try {
    c.mode = ParseRacingMode(j.at("mode").get<std::string>(), where);
    c.beams = j.at("beams").get<int>();
    c.fov = j.at("fov").get<double>();
    c.max_range = j.at("max_range").get<double>();
    c.noise_std = j.at("noise_std").get<double>();
    c.world_dt = j.at("world_dt").get<double>();
    c.action_repeat = j.at("action_repeat").get<int>();
    c.laps = j.at("laps").get<int>();
    c.time_limit = j.at("time_limit").get<double>();
    c.step_reward = j.at("step_reward").get<double>();
    c.finish_reward = j.at("finish_reward").get<double>();
    c.lap_time_penalty = j.at("lap_time_penalty").get<double>();
    c.discrete_steer = j.at("discrete_steer").get<std::vector<double>>();
    c.discrete_speed = j.at("discrete_speed").get<double>();
    c.speed_min = j.value("speed_min", 0.0);  // absent in the first policies: the vehicle's range
    c.speed_max = j.value("speed_max", 20.0);
    c.start_s = j.at("start_s").get<double>();
    c.start_s_range = j.at("start_s_range").get<double>();
    c.start_d_range = j.at("start_d_range").get<double>();
    c.start_yaw_range = j.at("start_yaw_range").get<double>();
    c.start_clearance = j.at("start_clearance").get<double>();
  } catch (const nlohmann::json::exception& e) {
    throw Error(where + ": environment description: " + e.what());
  }
  c.Validate();
  return c;
}

RacingEnv::RacingEnv(const TrackModel& track, const RacingEnvConfig& config, const VehicleParams& vehicle)
    : track_(&track), config_((config.Validate(), config)), vehicle_(vehicle), world_(track, vehicle, WorldFor(config)) {
  if (config_.mode == RacingMode::kDiscrete) {
    space_.discrete = true;
    space_.n = static_cast<int>(config_.discrete_steer.size());
  } else {
    space_.discrete = false;
    space_.low = {-1.0f, -1.0f};
    space_.high = {1.0f, 1.0f};
  }
  time_limit_ = config_.TimeLimit(track);
  speed_lo_ = std::max({0.0, vehicle_.v_min, config_.speed_min});
  speed_hi_ = std::min(vehicle_.v_max, config_.speed_max);
  if (!(speed_lo_ < speed_hi_)) throw Error("racing env: the speed range is empty within the vehicle's limits");
  start_line_ = DriveLine(track, vehicle_, VelocityProfileOptions{8.0, 0.8}, config_.start_clearance).line;
}

CarStart RacingEnv::DrawStart(Rng* rng) const {
  const double len = start_line_.length();
  for (int k = 0; k < kStartDraws; ++k) {
    const double s = std::fmod(std::fmod(config_.start_s + rng->Uniform(-config_.start_s_range, config_.start_s_range), len) + len, len);
    const double d = rng->Uniform(-config_.start_d_range, config_.start_d_range);
    const double dyaw = rng->Uniform(-config_.start_yaw_range, config_.start_yaw_range);
    CarStart c;
    start_line_.PointAt(s, &c.x, &c.y);
    const double yaw = start_line_.HeadingAt(s);
    c.x -= std::sin(yaw) * d;
    c.y += std::cos(yaw) * d;
    c.yaw = yaw + dyaw;
    const OrientedBox grown{c.x, c.y, c.yaw, vehicle_.length + 2 * kMinStartMargin, vehicle_.width + 2 * kMinStartMargin};
    if (track_->InCorridor(c.x, c.y) && !BoxHitsMap(track_->map(), grown)) return c;
  }
  throw Error("racing env: no start near s = " + std::to_string(config_.start_s) + " m of the line of track '" + track_->name() +
              "' keeps 0.1 m from the walls (move 'start_s' or shrink the start ranges)");
}

CarStart RacingEnv::StartAt(double s, double d) const {
  const double len = start_line_.length();
  s = std::fmod(std::fmod(s, len) + len, len);
  CarStart c;
  start_line_.PointAt(s, &c.x, &c.y);
  c.yaw = start_line_.HeadingAt(s);
  c.x -= std::sin(c.yaw) * d;
  c.y += std::cos(c.yaw) * d;
  return c;
}

void RacingEnv::Reset(std::span<float> obs) {
  const CarStart start = DrawStart(&rng_);
  ResetAt(start, rng_.NextU64(), obs);
}

void RacingEnv::ResetAt(const CarStart& start, std::uint64_t noise_seed, std::span<float> obs) {
  world_.Reset(std::span<const CarStart>(&start, 1), noise_seed);
  info_ = RacingEpisodeInfo{};
  Observe(obs);
}

CarCommand RacingEnv::Command(int index, std::span<const float> values) const {
  CarCommand cmd;
  if (config_.mode == RacingMode::kDiscrete) {
    GTOS_CHECK(index >= 0 && index < space_.n, "discrete action out of range");
    cmd.steer = config_.discrete_steer[static_cast<std::size_t>(index)];
    cmd.speed = config_.discrete_speed;
  } else {
    GTOS_CHECK(values.size() == 2, "continuous racing action has 2 entries");
    const double a0 = std::clamp(static_cast<double>(values[0]), -1.0, 1.0);
    const double a1 = std::clamp(static_cast<double>(values[1]), -1.0, 1.0);
    cmd.steer = 0.5 * (vehicle_.s_max + vehicle_.s_min) + 0.5 * (vehicle_.s_max - vehicle_.s_min) * a0;
    cmd.speed = 0.5 * (speed_hi_ + speed_lo_) + 0.5 * (speed_hi_ - speed_lo_) * a1;
  }
  return cmd;
}

StepResult RacingEnv::Step(int index, std::span<const float> values, std::span<float> obs) {
  const CarCommand cmd = Command(index, values);
  StepEvents ev;
  for (int k = 0; k < config_.action_repeat; ++k) {
    world_.Step(std::span<const CarCommand>(&cmd, 1), &ev);
    const CarState& c = world_.state().cars[0];
    if (ev.lap_completed[0] && info_.laps < kMaxLaps) info_.lap_times[static_cast<std::size_t>(info_.laps)] = c.last_lap_time;
    info_.laps = c.laps;
    info_.max_speed = std::max(info_.max_speed, c.x[kV]);
    if (Diverged(c.x)) {
      info_.diverged = true;
      info_.collision = true;  // a failure like a crash (see racing_env.h)
      break;
    }
    if (c.collision != CollisionKind::kNone) {
      info_.collision = true;
      info_.collision_kind = c.collision;
      break;
    }
    if (c.laps >= config_.laps) {
      info_.finished = true;
      info_.race_time = c.last_lap_end;
      break;
    }
    if (world_.state().time >= time_limit_ - 1e-9) {
      info_.timed_out = true;
      break;
    }
  }
  info_.time = world_.state().time;
  info_.progress = world_.state().cars[0].progress;
  StepResult r;
  if (info_.collision) {
    r.terminated = true;
  } else {
    r.reward = config_.step_reward;
    if (info_.finished) {
      r.reward += config_.finish_reward - config_.lap_time_penalty * info_.race_time;
      r.terminated = true;
    } else if (info_.timed_out) {
      r.truncated = true;
    }
  }
  Observe(obs);
  return r;
}

void RacingEnv::Observe(std::span<float> obs) {
  GTOS_CHECK(static_cast<int>(obs.size()) == config_.beams, "observation buffer size differs from the beams");
  const std::span<const float> scan = world_.Scan(0);
  const auto inv = static_cast<float>(1.0 / config_.max_range);
  for (std::size_t i = 0; i < obs.size(); ++i) obs[i] = scan[i] * inv;
}

}  // namespace gtos::rl
