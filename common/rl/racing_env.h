// F1TENTH single-agent racing as a PPO environment (issue 15, Table 1), on the project's own
// simulator (common/sim World: dynamic single-track model, walls, Frenet laps, LiDAR).
//
// Observation: the LiDAR ranges divided by max_range (so in [0, 1]), `beams` beams over the
// scanner's 4.7 rad field of view. The default, 84 beams, is exactly every 13th beam of the
// 1080-beam F1TENTH scan (1079 = 13 · 83, so beam i of 84 has the angle of beam 13i of 1080),
// simulated directly: adjacent beams of the full scan are 4.4 mrad apart (2 cm at 5 m), so the
// subset loses little, and it keeps the first layer (94 % of a 64-64 network's weights at 1080
// inputs) and the scan 13x smaller.
//
// Actions (the vehicle's command: target steering angle and speed, held for one step):
//  * continuous: a ∈ [−1, 1]² mapped affinely onto [s_min, s_max] x [speed_min, speed_max]
//    (±0.4189 rad, 0..20 m/s = [max(0, v_min), v_max]): the unit box of the MuJoCo tasks that CleanRL's
//    ppo_continuous_action.py is tuned on, so its initial std of 1 means the same there and here.
//    Not reverse (v_min = −5 m/s): backwards above 0.5 m/s the simulator's single-track model
//    (as the gym's) is unstable — measured: the yaw rate grows ×3 per 0.01 s to 10⁴ rad/s, the yaw
//    to ∞, and the collision check then reads outside the map;
//  * discrete: steer {0.3, −0.3, 0.0} rad at 5.0 m/s.
// One step = action_repeat simulator steps of world_dt (default 5 x 0.01 s = 0.05 s, 20 Hz:
// twice the lattice planner's replanning rate; a lap of Spielberg is ~1,350 steps at 5 m/s).
//
// Reward: step_reward (0.01) for every step without collision; on completing `laps` (2) laps
// without collision, + finish_reward (40) − lap_time_penalty (0.1 per s) · the laps' total time;
// a collision ends the episode (terminated, that step rewards 0), and so does a divergence of the
// dynamics (|yaw rate| > 50 rad/s, |slip| > 3 rad or a non-finite state: a spin no car survives,
// counted as a crash); the time limit (default laps · line length / 2 m/s + 10 s, as `gtos sim`)
// truncates it.
//
// Starts: on the race line as `gtos sim` drives it (solo_laps.h DriveLine: the track's race line
// moved to start_clearance = 0.45 m from the walls where it passes closer: the shipped lines
// touch walls, 0.14 m on Spielberg's start straight) at arc length start_s + U(±start_s_range) m,
// U(±start_d_range) m to the side, heading the line's + U(±start_yaw_range) rad, standing still;
// a draw whose footprint is within 0.1 m of a wall is redrawn. Laps and progress count along the
// track's reference line, as everywhere in the simulator.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "common/core/random.h"
#include "common/rl/env.h"
#include "common/sim/world.h"
#include "common/track/track.h"

namespace gtos::rl {

enum class RacingMode { kContinuous, kDiscrete };
const char* RacingModeName(RacingMode m);
RacingMode ParseRacingMode(const std::string& name, const std::string& where);

struct RacingEnvConfig {
  RacingMode mode = RacingMode::kContinuous;
  int beams = 84;
  double fov = 4.7;
  double max_range = 30.0;
  double noise_std = 0.01;
  double world_dt = 0.01;
  int action_repeat = 5;
  int laps = 2;
  double time_limit = 0.0;  // s; 0: laps * reference length / 2 m/s + 10 s
  double step_reward = 0.01;
  double finish_reward = 40.0;
  double lap_time_penalty = 0.1;  // per second of the laps' total time
  std::vector<double> discrete_steer{0.3, -0.3, 0.0};
  double discrete_speed = 5.0;
  // The continuous speed range, clamped to [max(0, v_min), v_max] of the vehicle; the defaults
  // are that whole range (a variant may raise speed_min: a car that cannot stop).
  double speed_min = 0.0;
  double speed_max = 20.0;
  double start_s = 0.0;
  double start_s_range = 1.0;
  double start_d_range = 0.15;
  double start_yaw_range = 0.05;
  double start_clearance = 0.45;

  double step_seconds() const { return action_repeat * world_dt; }
  double TimeLimit(const TrackModel& track) const {
    return time_limit > 0.0 ? time_limit : laps * track.length() / 2.0 + 10.0;
  }
  void Validate() const;  // gtos::Error naming the field
  nlohmann::json ToJson() const;
  // From a policy file's env description; `where` names the source in errors.
  static RacingEnvConfig FromJson(const nlohmann::json& j, const std::string& where);
};

inline constexpr int kMaxLaps = 16;

// How the current (or last) episode went.
struct RacingEpisodeInfo {
  int laps = 0;
  std::array<double, kMaxLaps> lap_times{};
  bool collision = false;  // a wall or car, or a divergence
  CollisionKind collision_kind = CollisionKind::kNone;
  bool diverged = false;
  bool finished = false;   // `laps` laps without collision
  bool timed_out = false;
  double time = 0.0;       // simulated s
  double race_time = 0.0;  // the laps' total time when finished
  double progress = 0.0;   // m along the reference line
  double max_speed = 0.0;
};

class RacingEnv final : public Env {
 public:
  RacingEnv(const TrackModel& track, const RacingEnvConfig& config, const VehicleParams& vehicle = {});

  int obs_dim() const override { return config_.beams; }
  const ActionSpace& action_space() const override { return space_; }
  void Seed(std::uint64_t seed) override { rng_ = Rng(seed); }
  void Reset(std::span<float> obs) override;
  StepResult Step(int index, std::span<const float> values, std::span<float> obs) override;
  nlohmann::json Describe() const override { return config_.ToJson(); }

  // A start drawn as Reset draws it.
  CarStart DrawStart(Rng* rng) const;
  // The start at arc length s of the start line, d to its left, on its heading, standing
  // (unperturbed; `gtos sim --policy`). Throws gtos::Error when it touches a wall.
  CarStart StartAt(double s, double d) const;
  // Starts an episode at a given pose with the given LiDAR noise seed.
  void ResetAt(const CarStart& start, std::uint64_t noise_seed, std::span<float> obs);
  // The simulator command of an action.
  CarCommand Command(int index, std::span<const float> values) const;

  const RacingEnvConfig& config() const { return config_; }
  const RacingEpisodeInfo& info() const { return info_; }
  const World& world() const { return world_; }
  const ClosedPolyline& start_line() const { return start_line_; }
  double time_limit() const { return time_limit_; }

 private:
  void Observe(std::span<float> obs);

  const TrackModel* track_;
  RacingEnvConfig config_;
  ClosedPolyline start_line_;
  VehicleParams vehicle_;
  World world_;
  ActionSpace space_;
  Rng rng_;
  double time_limit_ = 0.0;
  double speed_lo_ = 0.0, speed_hi_ = 0.0;
  RacingEpisodeInfo info_;
};

}  // namespace gtos::rl
