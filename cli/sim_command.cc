// `gtos sim`: drive one car solo laps on a track folder with pure pursuit.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "common/control/solo_laps.h"
#include "common/core/error.h"
#include "common/raceline/min_curvature.h"
#include "common/viz/map_canvas.h"
#include "common/core/cli_checks.h"
#include "cli/commands.h"
#include "cli/outputs.h"
#if GTOS_HAVE_RL
#include "cli/sim_policy.h"
#endif

namespace gtos::cli {
namespace {

struct SimArgs {
  std::string track;
  int laps = 1;
  bool json = false;
  std::string render;
  std::string vehicle;
  std::string agent;
  bool frenet = false;             // drive with the Frenet-frame planner
  std::string raceline;            // drive this TUM-format line instead of the shipped one
  bool optimize_raceline = false;  // drive GTOS's minimum-curvature line
  double start_s = 0.0;
  double start_d = 0.0;
  double time_limit = 0.0;
  double speed_scale = 1.0;
  double min_clearance = 0.45;
  PurePursuitConfig pursuit{};
  bool geometric_pursuit = false;  // the classic kinematic pure pursuit instead of the vehicle-model form
  std::uint64_t seed = 1;
  std::string policy;  // drive this PPO policy (worker/sim_policy.cc)
};

int RunSimAgent(const SimArgs& a) {
  const TrackModel track = TrackModel::Load(a.track);
  if (!a.vehicle.empty()) throw Error("sim: --vehicle is not supported together with --agent or --frenet yet");
  if (!a.raceline.empty() || a.optimize_raceline) {
    throw Error("sim: --agent and --frenet plan around the track's race line; --raceline/--optimize-raceline are not supported with them yet");
  }
  if (a.frenet && !a.agent.empty()) throw Error("sim: give --agent FILE or --frenet, not both");
  const char* driver = a.frenet ? "frenet planner" : "lattice planner";
  const SoloAgentResult r = a.frenet ? RunSoloFrenet(track, a.laps, a.start_s, a.time_limit, a.seed, a.speed_scale)
                                     : RunSoloAgent(track, a.agent, a.laps, a.start_s, a.time_limit, a.seed);
  if (!a.render.empty()) {
    MapCanvas canvas(track);
    canvas.DrawPolyline(track.reference().x(), track.reference().y(), {120, 120, 255}, 1, true);
    canvas.DrawLegendEntry("race line", {120, 120, 255}, 0);
    canvas.DrawColoredPath(r.path_x, r.path_y, r.path_v, 0.0, std::max(1.0, r.max_speed), "speed (m/s)");
    char buf[160];
    std::snprintf(buf, sizeof(buf), "%s, %s: %d/%d laps%s", track.name().c_str(), driver, r.laps_completed,
                  a.laps, r.collision ? ", COLLISION" : "");
    canvas.DrawText(buf, 0);
    canvas.Save(a.render);
  }
  nlohmann::json j;
  j["track"] = track.name();
  j["driver"] = driver;
  if (!a.frenet) j["agent"] = a.agent;
  j["laps_requested"] = a.laps;
  j["laps_completed"] = r.laps_completed;
  j["lap_times_s"] = r.lap_times;
  j["collision"] = r.collision;
  j["collision_kind"] = CollisionKindName(r.collision_kind);
  if (r.collision) j["collision_time_s"] = r.collision_time;
  j["sim_time_s"] = r.time;
  j["progress_m"] = r.progress;
  j["max_speed_mps"] = r.max_speed;
  j["line_profile_lap_time_s"] = r.line_profile_lap_time;
  if (a.json) {
    std::printf("%s\n", j.dump().c_str());
  } else {
    std::printf("%s\n", j.dump(2).c_str());
  }
  return r.collision || r.laps_completed < a.laps ? 3 : 0;
}

int RunSim(const SimArgs& a) {
  std::vector<std::filesystem::path> inputs = TrackInputs(a.track);
  for (const std::string& f : {a.agent, a.policy, a.vehicle, a.raceline}) {
    if (!f.empty()) inputs.emplace_back(f);
  }
  CheckOutputs({{"--render", a.render}}, inputs);
  if (a.pursuit.lookahead_min > a.pursuit.lookahead_max) {
    throw Error("sim: --lookahead-min " + std::to_string(a.pursuit.lookahead_min) + " exceeds --lookahead-max " +
                std::to_string(a.pursuit.lookahead_max) + " (give min <= max)");
  }
  if (!a.policy.empty()) {
#if !GTOS_HAVE_RL
    throw Error("sim: --policy needs a build with the rl area (it is in GTOS_SKIP_AREAS)");
#else
    if (!a.agent.empty() || !a.raceline.empty() || a.optimize_raceline || !a.vehicle.empty()) {
      throw Error("sim: --policy drives a PPO policy on the gym vehicle; --agent, --raceline, --optimize-raceline and --vehicle do not apply");
    }
    return RunSimPolicy(SimPolicyArgs{a.track, a.policy, a.render, a.laps, a.start_s, a.start_d, a.time_limit, a.seed, a.json});
#endif
  }
  if (!a.agent.empty() || a.frenet) return RunSimAgent(a);
  if (!a.raceline.empty() && a.optimize_raceline) {
    throw Error("sim: give --raceline FILE or --optimize-raceline, not both");
  }
  TrackModel track = TrackModel::Load(a.track);
  const VehicleParams params = a.vehicle.empty() ? VehicleParams{} : LoadVehicleParams(a.vehicle);
  if (a.optimize_raceline) {
    track.SetRaceLine(OptimizeMinCurvature(track, params, MinCurvatureOptions{}, VelocityProfileOptions{8.0, 1.0}).line);
  } else if (!a.raceline.empty()) {
    track.SetRaceLine(ReadRaceLineCsv(a.raceline));
  }
  SoloLapsOptions o;
  o.laps = a.laps;
  o.start_s = a.start_s;
  o.start_d = a.start_d;
  o.time_limit = a.time_limit;
  o.seed = a.seed;
  o.pursuit = a.pursuit;
  o.pursuit.speed_scale = a.speed_scale;
  o.vehicle_model_pursuit = !a.geometric_pursuit;
  // The demo's tracker margin applies to every line: pure pursuit strays 0.1-0.15 m from a line
  // at these speeds (the geometric form 0.2-0.3 m), about the optimizer's wall margin
  // (tests/raceline/shipped_tracks_test).
  o.min_clearance = a.min_clearance;
  o.record_every = a.render.empty() ? 0 : 2;
  const SoloLapsResult r = RunSoloLaps(track, params, o);

  if (!a.render.empty()) {
    MapCanvas canvas(track);
    if (track.has_raceline()) {
      canvas.DrawPolyline(track.raceline().line.x(), track.raceline().line.y(), {120, 120, 255}, 1, true);
      canvas.DrawLegendEntry("race line", {120, 120, 255}, 0);
    }
    canvas.DrawPolyline(track.centerline().line.x(), track.centerline().line.y(), {170, 170, 170}, 1, true);
    canvas.DrawLegendEntry("centerline", {170, 170, 170}, 1);
    canvas.DrawColoredPath(r.path_x, r.path_y, r.path_v, 0.0, std::max(1.0, r.max_speed), "speed (m/s)");
    if (!r.path_x.empty()) canvas.DrawMarker(r.path_x.front(), r.path_y.front(), {0, 160, 0}, 6);
    if (r.collision) canvas.DrawMarker(r.collision_x, r.collision_y, {220, 0, 0}, 8);
    char buf[256];
    std::string laps;
    for (double t : r.lap_times) {
      std::snprintf(buf, sizeof(buf), "%s%.2f", laps.empty() ? "" : ", ", t);
      laps += buf;
    }
    std::snprintf(buf, sizeof(buf), "%s: %d/%d laps, lap times [%s] s%s", track.name().c_str(),
                  r.laps_completed, a.laps, laps.c_str(), r.collision ? ", COLLISION" : "");
    canvas.DrawText(buf, 0);
    canvas.Save(a.render);
  }

  if (a.json) {
    nlohmann::json j;
    j["track"] = track.name();
    j["laps_requested"] = a.laps;
    j["laps_completed"] = r.laps_completed;
    j["lap_times_s"] = r.lap_times;
    j["collision"] = r.collision;
    j["collision_kind"] = CollisionKindName(r.collision_kind);
    if (r.collision) {
      j["collision_time_s"] = r.collision_time;
      j["collision_xy"] = {r.collision_x, r.collision_y};
    }
    j["timed_out"] = r.timed_out;
    j["sim_time_s"] = r.time;
    j["progress_m"] = r.progress;
    j["max_speed_mps"] = r.max_speed;
    j["max_tracking_error_m"] = r.max_tracking_error;
    j["max_abs_slip_rad"] = r.max_abs_slip;
    j["min_wall_clearance_m"] = r.min_wall_clearance;
    j["line_source"] = r.line_source;
    j["line_profile_lap_time_s"] = r.line_profile_lap_time;
    j["line_points_moved"] = r.clearance.points_moved;
    j["line_max_shift_m"] = r.clearance.max_shift;
    j["track_length_m"] = track.length();
    std::printf("%s\n", j.dump().c_str());
  } else {
    std::printf("track %s (%s, %.2f m)\n", track.name().c_str(), r.line_source.c_str(), track.length());
    for (std::size_t i = 0; i < r.lap_times.size(); ++i) {
      std::printf("  lap %zu: %.3f s\n", i + 1, r.lap_times[i]);
    }
    std::printf("laps completed %d/%d, max speed %.2f m/s, min wall clearance %.3f m%s\n",
                r.laps_completed, a.laps, r.max_speed, r.min_wall_clearance,
                r.collision ? (std::string(", collision with ") + CollisionKindName(r.collision_kind)).c_str()
                            : (r.timed_out ? ", timed out" : ""));
  }
  return r.collision || r.timed_out ? 3 : 0;
}

}  // namespace

std::function<int()> RegisterSim(CLI::App* app) {
  auto a = std::make_shared<SimArgs>();
  app->add_option("--track", a->track, "Track folder in the F1TENTH format (<Name>_map.yaml, "
                  "<Name>_centerline.csv, optional <Name>_raceline.csv)")->required();
  app->add_option("--laps", a->laps, "Laps to drive")->check(CLI::Range(1, 1000))->capture_default_str();
  app->add_flag("--json", a->json, "Print one JSON object: laps_completed, lap_times_s, collision, ...");
  app->add_option("--render", a->render, "Write a PNG of the map, the race line and the driven path coloured by speed");
  app->add_option("--agent", a->agent, "Drive with the lattice planner and this agent YAML (gamma, w_mc, ..., w_v2) "
                  "instead of pure pursuit on the race line");
  app->add_option("--policy", a->policy, "Drive this PPO policy (gtos-trainer ppo's policy.gtospol) on its own "
                  "observations and actions instead of pure pursuit; starts on the race line at --start-s/--start-d");
  app->add_flag("--frenet", a->frenet, "Drive with the Frenet-frame sampling planner (quintic/quartic "
                "polynomials, Werling et al. 2010) on the demo's line instead of pure pursuit");
  app->add_option("--vehicle", a->vehicle, "YAML of vehicle parameters (default: F1TENTH gym parameters)");
  app->add_option("--raceline", a->raceline, "Drive this race line (TUM CSV, e.g. from `gtos raceline`) instead "
                  "of the track's shipped one; Frenet progress and laps follow it too");
  app->add_flag("--optimize-raceline", a->optimize_raceline, "Drive GTOS's minimum-curvature race line, "
                "optimized at start (see `gtos raceline`)");
  // Every number is checked finite and in range: CLI11's Range lets NaN through (cli_checks.h).
  app->add_option("--start-s", a->start_s, "Start at this arc length (m) of the race line")
      ->check(cli::FiniteRange(-1e6, 1e6))->capture_default_str();
  app->add_option("--start-d", a->start_d, "Start this far (m) to the left (+) or right (-) of the race line")
      ->check(cli::FiniteRange(-100.0, 100.0))->capture_default_str();
  app->add_option("--time-limit", a->time_limit, "Simulated-time limit in s (0: laps * length / 2 m/s + 10 s)")
      ->check(cli::FiniteRange(0.0, 1e6))->capture_default_str();
  app->add_option("--speed-scale", a->speed_scale, "Scale of the race line's speed profile")->check(cli::FiniteRange(0.05, 2.0))->capture_default_str();
  app->add_option("--min-clearance", a->min_clearance, "Move the followed line this far (m) from wall "
                  "cells where it passes closer (the shipped lines touch walls); 0: follow it as is")
      ->check(cli::FiniteRange(0.0, 1.0))->capture_default_str();
  app->add_option("--lookahead-min", a->pursuit.lookahead_min, "Pure pursuit: lookahead at standstill (m)")
      ->check(cli::FiniteRange(0.01, 100.0))->capture_default_str();
  app->add_option("--lookahead-gain", a->pursuit.lookahead_gain, "Pure pursuit: lookahead growth with speed (s)")
      ->check(cli::FiniteRange(0.0, 100.0))->capture_default_str();
  app->add_option("--lookahead-max", a->pursuit.lookahead_max, "Pure pursuit: largest lookahead (m)")
      ->check(cli::FiniteRange(0.01, 100.0))->capture_default_str();
  app->add_flag("--geometric-pursuit", a->geometric_pursuit, "Pure pursuit: the classic kinematic law (rear "
                "axle, body heading, steer = atan(L kappa)) instead of the default vehicle-model form, which "
                "compensates the steering delay, the rear axle's slip and the understeer of the simulated car");
  app->add_option("--seed", a->seed, "Seed of the LiDAR noise")->capture_default_str();
  app->footer("Exit status: 0 when all laps were completed without collision, 3 on a collision or "
              "time-out, 1 on bad input (with a one-line reason).");
  return [a] { return RunSim(*a); };
}

}  // namespace gtos::cli
