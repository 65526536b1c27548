#include "cli/sim_policy.h"

#include <algorithm>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "common/rl/evaluate.h"
#include "common/rl/policy_file.h"
#include "common/viz/map_canvas.h"

namespace gtos::cli {

int RunSimPolicy(const SimPolicyArgs& a) {
  const TrackModel track = TrackModel::Load(a.track);
  const rl::PolicyModel policy = rl::LoadPolicy(a.policy);
  const rl::RacingEnvConfig config = rl::PolicyRacingConfig(policy, a.policy, a.laps, a.time_limit);
  rl::RacingEnv env(track, config);
  rl::PolicyRunner runner(policy);
  const CarStart start = env.StartAt(a.start_s, a.start_d);
  Rng rng(DeriveSeed(a.seed, 1));
  const rl::TrialResult r =
      rl::RunPolicyEpisode(&env, &runner, start, a.seed, !a.stochastic, &rng, a.render.empty() ? 0 : 1);
  const std::string mode = rl::RacingModeName(config.mode);
  if (!a.render.empty()) {
    MapCanvas canvas(track);
    canvas.DrawPolyline(track.reference().x(), track.reference().y(), {120, 120, 255}, 1, true);
    canvas.DrawLegendEntry("race line", {120, 120, 255}, 0);
    canvas.DrawColoredPath(r.path_x, r.path_y, r.path_v, 0.0, std::max(1.0, r.max_speed), "speed (m/s)");
    if (!r.path_x.empty()) canvas.DrawMarker(r.path_x.front(), r.path_y.front(), {0, 160, 0}, 6);
    if (r.collision && !r.path_x.empty()) canvas.DrawMarker(r.path_x.back(), r.path_y.back(), {220, 0, 0}, 8);
    char buf[200];
    std::snprintf(buf, sizeof(buf), "%s, PPO %s: %d/%d laps%s", track.name().c_str(), mode.c_str(), r.laps_completed, config.laps,
                  r.collision ? ", COLLISION" : (r.timed_out ? ", timed out" : ""));
    canvas.DrawText(buf, 0);
    canvas.Save(a.render);
  }
  nlohmann::json j;
  j["track"] = track.name();
  j["driver"] = "ppo " + mode;
  j["policy"] = a.policy;
  j["laps_requested"] = config.laps;
  j["laps_completed"] = r.laps_completed;
  j["lap_times_s"] = r.lap_times;
  j["collision"] = r.collision;
  j["collision_kind"] = r.diverged ? "diverged" : CollisionKindName(r.collision_kind);
  if (r.collision) {
    j["collision_time_s"] = r.sim_time;
    if (!r.path_x.empty()) j["collision_xy"] = {r.path_x.back(), r.path_y.back()};
  }
  j["timed_out"] = r.timed_out;
  j["time_limit_s"] = env.time_limit();
  j["sim_time_s"] = r.sim_time;
  j["progress_m"] = r.progress;
  j["max_speed_mps"] = r.max_speed;
  j["track_length_m"] = track.length();
  std::printf("%s\n", a.json ? j.dump().c_str() : j.dump(2).c_str());
  return r.success ? 0 : 3;
}

}  // namespace gtos::cli
