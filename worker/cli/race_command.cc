// `gtos race`: one head-to-head race of two lattice-planner agents; and the planner-driven solo
// laps of `gtos sim --agent`.
#include <cmath>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>


#include "common/core/error.h"
#include "common/planner/race_setup.h"
#include "common/raceline/velocity_profile.h"
#include "common/planner/rollout.h"
#include "common/viz/map_canvas.h"
#include "common/core/cli_checks.h"
#include "worker/cli/commands.h"
#include "worker/cli/outputs.h"
#include "worker/cli/race_video.h"

namespace gtos::cli {
namespace {

void LogToStderr(const std::string& msg) { std::fprintf(stderr, "gtos: %s\n", msg.c_str()); }

struct RaceArgs {
  std::string track, ego, opp, render, video;
  double duration = 8.0;
  bool json = false;
  double ego_s = 0.0, opp_s = 4.0, ego_d = 0.0, opp_d = 0.0, v0 = 3.0;
  double lidar_hz = 40.0, tau_max = 10.0;
  std::uint64_t seed = 1;
};

nlohmann::json CarJson(const CarOutcome& c) {
  nlohmann::json j;
  j["progress_m"] = c.progress;
  j["collision"] = c.collision;
  j["collision_kind"] = CollisionKindName(c.collision_kind);
  if (c.collision) {
    j["collision_time_s"] = c.collision_time;
    j["collided_with"] = c.collided_with;
  }
  j["f_agg"] = c.f_agg;
  j["f_res"] = c.f_res;
  j["overtakes"] = c.overtakes;
  j["lidar_steps"] = c.lidar_steps;
  j["plans"] = c.plans;
  j["infeasible_plans"] = c.infeasible_plans;
  j["unreachable_goals"] = c.unreachable_goals;
  return j;
}

int RunRace(const RaceArgs& a) {
  std::vector<std::filesystem::path> inputs = TrackInputs(a.track);
  inputs.emplace_back(a.ego);
  inputs.emplace_back(a.opp);
  CheckOutputs({{"--render", a.render}, {"--video", a.video}}, inputs);
  const TrackModel track = TrackModel::Load(a.track);
  const AgentParams ego = LoadAgentParams(a.ego), opp = LoadAgentParams(a.opp);
  const VehicleParams vehicle;
  const RaceLine line = PlannerLine(track, vehicle);
  const SpiralLut& lut = SharedSpiralLut({}, &LogToStderr);
  Race race(track, line, lut, vehicle);
  const CarStart starts[2] = {Race::OnLine(line, a.ego_s, a.ego_d, a.v0), Race::OnLine(line, a.opp_s, a.opp_d, a.v0)};
  const RaceSnapshot start = race.Start(starts, a.seed);
  RolloutConfig cfg;
  cfg.duration = a.duration;
  cfg.lidar_hz = a.lidar_hz;
  cfg.tau_max = a.tau_max;
  cfg.record_every = 2;
  const AgentParams agents[2] = {ego, opp};
  std::unique_ptr<RaceVideoWriter> video;
  StepObserver observer;
  if (!a.video.empty()) {
    video = std::make_unique<RaceVideoWriter>(track, a.video);
    observer = [&](const World& w, const RaceSnapshot& s, const PlannerScratch& sc) { video->Frame(w, s, sc); };
  }
  const RolloutResult r = race.Run(start, agents, cfg, observer);
  if (video) video->Finish();  // renamed into place only now: a failed race leaves no video
  if (!a.render.empty()) {
    MapCanvas canvas(track);
    canvas.DrawPolyline(line.line.x(), line.line.y(), {170, 170, 255}, 1, true);
    const Rgb colors[2] = {{220, 40, 40}, {40, 90, 220}};
    for (int i = 0; i < 2; ++i) {
      std::vector<double> x, y;
      for (const PoseSample& p : r.trajectories[i]) {
        x.push_back(p.x);
        y.push_back(p.y);
      }
      canvas.DrawPolyline(x, y, colors[i], 3, false);
      if (!x.empty()) canvas.DrawMarker(x.back(), y.back(), colors[i], 6);
    }
    canvas.DrawLegendEntry("ego", colors[0], 0);
    canvas.DrawLegendEntry("opponent", colors[1], 1);
    canvas.DrawLegendEntry("planner line", {170, 170, 255}, 2);
    char buf[200];
    std::snprintf(buf, sizeof(buf), "%.1f s: ego %.1f m, opp %.1f m, overtakes %zu%s", r.time, r.cars[0].progress,
                  r.cars[1].progress, r.overtakes.size(), r.cars[0].collision || r.cars[1].collision ? ", COLLISION" : "");
    canvas.DrawText(buf, 0);
    canvas.Save(a.render);
  }
  nlohmann::json j;
  j["track"] = track.name();
  j["duration_s"] = r.time;
  j["ego"] = CarJson(r.cars[0]);
  j["opp"] = CarJson(r.cars[1]);
  j["overtakes"] = r.overtakes.size();
  j["gap_m"] = r.gap_m;
  if (a.json) {
    std::printf("%s\n", j.dump().c_str());
  } else {
    std::printf("%s\n", j.dump(2).c_str());
  }
  return 0;
}

}  // namespace

std::function<int()> RegisterRace(CLI::App* app) {
  auto a = std::make_shared<RaceArgs>();
  app->add_option("--track", a->track, "Track folder in the F1TENTH format")->required();
  app->add_option("--ego", a->ego, "Agent YAML of the ego car (gamma, w_mc, w_al, w_hys, w_do, w_co, w_v1, w_v2)")->required();
  app->add_option("--opp", a->opp, "Agent YAML of the opponent")->required();
  app->add_option("--duration", a->duration, "Race length (s)")->check(cli::FiniteRange(0.01, 3600.0))->capture_default_str();
  app->add_flag("--json", a->json, "Print one JSON object: per car progress_m, collision, f_agg, f_res; overtakes");
  app->add_option("--render", a->render, "PNG of both paths on the map");
  app->add_option("--video", a->video, "MJPG AVI of the race (map, cars, chosen paths, candidates faint)");
  app->add_option("--ego-s", a->ego_s, "Ego start: arc length on the planner line (m)")
      ->check(cli::FiniteRange(-1e6, 1e6))->capture_default_str();
  app->add_option("--opp-s", a->opp_s, "Opponent start: arc length (m)")->check(cli::FiniteRange(-1e6, 1e6))->capture_default_str();
  app->add_option("--ego-d", a->ego_d, "Ego start: lateral offset, + left (m)")->check(cli::FiniteRange(-100.0, 100.0))->capture_default_str();
  app->add_option("--opp-d", a->opp_d, "Opponent start: lateral offset (m)")->check(cli::FiniteRange(-100.0, 100.0))->capture_default_str();
  app->add_option("--v0", a->v0, "Start speed of both cars (m/s)")->check(cli::FiniteRange(0.0, 20.0))->capture_default_str();
  app->add_option("--lidar-hz", a->lidar_hz, "LiDAR rate for f_res (Hz; <= 0: every step)")
      ->check(cli::FiniteRange(-1.0, 1000.0))->capture_default_str();
  app->add_option("--tau-max", a->tau_max, "Cap of the time to collision in f_res (s)")
      ->check(cli::FiniteRange(0.01, 1000.0))->capture_default_str();
  app->add_option("--seed", a->seed, "Seed of the LiDAR noise")->capture_default_str();
  return [a] { return RunRace(*a); };
}

SoloAgentResult RunSoloAgent(const TrackModel& track, const std::string& agent_file, int laps,
                             double start_s, double time_limit, std::uint64_t seed) {
  const AgentParams agent = LoadAgentParams(agent_file);
  const VehicleParams vehicle;
  const RaceLine line = PlannerLine(track, vehicle);
  const SpiralLut& lut = SharedSpiralLut({}, &LogToStderr);
  Race race(track, line, lut, vehicle);
  const CarStart start = Race::OnLine(line, start_s, 0.0, 0.0);
  const RaceSnapshot snap = race.Start(std::span<const CarStart>(&start, 1), seed);
  RolloutConfig cfg;
  cfg.duration = time_limit > 0.0 ? time_limit : laps * track.length() / 2.0 + 10.0;
  cfg.stop_after_laps = laps;
  cfg.record_every = 2;
  cfg.lidar_hz = 0.5;  // f_res is not needed here; keep scans rare
  const RolloutResult r = race.Run(snap, std::span<const AgentParams>(&agent, 1), cfg);
  SoloAgentResult out;
  out.lap_times = r.cars[0].lap_times;
  out.laps_completed = static_cast<int>(r.cars[0].lap_times.size());
  out.collision = r.cars[0].collision;
  out.collision_kind = r.cars[0].collision_kind;
  out.collision_time = r.cars[0].collision_time;
  out.time = r.time;
  out.progress = r.cars[0].progress;
  for (const PoseSample& p : r.trajectories[0]) {
    out.path_x.push_back(p.x);
    out.path_y.push_back(p.y);
    out.path_v.push_back(p.v);
    out.max_speed = std::max(out.max_speed, p.v);
  }
  out.line_profile_lap_time = ProfileLapTime(line);
  return out;
}

}  // namespace gtos::cli
