// `gtos race`: one head-to-head race of two lattice-planner agents; and the planner-driven solo
// laps of `gtos sim --agent`.
#include <cmath>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>


#include "common/core/error.h"
#include "common/control/solo_laps.h"
#include "common/planner/frenet_planner.h"
#include "common/planner/race_setup.h"
#include "common/raceline/velocity_profile.h"
#include "common/planner/rollout.h"
#include "common/viz/map_canvas.h"
#include "common/core/cli_checks.h"
#include "cli/commands.h"
#include "cli/outputs.h"
#include "cli/race_video.h"
#include "cli/racer_race.h"

namespace gtos::cli {
namespace {

void LogToStderr(const std::string& msg) { std::fprintf(stderr, "gtos: %s\n", msg.c_str()); }

struct RaceArgs {
  RacerRaceArgs racer;  // --ego-racer / --pull: the online racer of a run (racer_race.cc)
  std::string track, ego, opp, render, video;
  std::string opp_planner = "lattice";  // lattice | frenet | pursuit
  double opp_speed_scale = 1.0;         // frenet / pursuit: scale of their line's speed profile
  double side_by_side = 0.0;            // > 0: both on the start line --ego-s, this far apart
  bool ego_right = false;               // side by side: the ego on the right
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
  {
    std::vector<std::filesystem::path> inputs = TrackInputs(a.track);
    for (const std::string& f : {a.ego, a.opp, a.racer.ego_racer, a.racer.opp_racer}) {
      if (!f.empty()) inputs.emplace_back(f);
    }
    CheckOutputs({{"--render", a.render}, {"--video", a.video}}, inputs);
  }
  if (!a.racer.ego_racer.empty() || !a.racer.pull.empty()) {
    if (!a.ego.empty()) throw Error("race: give --ego AGENT.yaml or --ego-racer/--pull, not both");
    RacerRaceArgs r = a.racer;
    r.track = a.track;
    r.opp = a.opp;
    r.opp_planner = a.opp_planner;
    r.opp_speed_scale = a.opp_speed_scale;
    r.render = a.render;
    r.video = a.video;
    r.json = a.json;
    r.start_s = a.ego_s;
    r.ego_right = a.ego_right;
    r.v0 = a.v0;
    r.seed = a.seed;
    if (a.side_by_side > 0.0) r.lateral_m = 0.5 * a.side_by_side;
    return RunRacerRace(r);
  }
  if (a.ego.empty()) throw Error("race: give --ego AGENT.yaml, or --ego-racer BUNDLE / --pull NAME for a run's racer");
  const TrackModel track = TrackModel::Load(a.track);
  if (a.opp_planner == "lattice" && a.opp.empty()) throw Error("race: --opp AGENT.yaml is needed with --opp-planner lattice");
  const AgentParams ego = LoadAgentParams(a.ego), opp = a.opp.empty() ? AgentParams{} : LoadAgentParams(a.opp);
  const VehicleParams vehicle;
  const RaceLine line = PlannerLine(track, vehicle);
  const SpiralLut& lut = SharedSpiralLut({}, &LogToStderr);
  Race race(track, line, lut, vehicle);
  double ego_s = a.ego_s, opp_s = a.opp_s, ego_d = a.ego_d, opp_d = a.opp_d;
  if (a.side_by_side > 0.0) {
    // Side by side on the start line: the corridor across the line at ego_s (cells at least
    // 0.25 m from a wall), the cars `side_by_side` apart around its middle.
    auto free_to = [&](double sign) {
      double d = 0.0;
      for (; d < 5.0; d += 0.02) {
        const CarStart c = Race::OnLine(line, ego_s, sign * (d + 0.02), 0.0);
        if (!track.InCorridor(c.x, c.y) || track.WallDistance(c.x, c.y) < 0.25) break;
      }
      return sign * d;
    };
    const double left = free_to(1.0), right = free_to(-1.0);
    if (left - right < a.side_by_side) {
      throw Error("race: the corridor at s = " + std::to_string(ego_s) + " m is " + std::to_string(left - right + 0.5) +
                  " m wide, too narrow for --side-by-side " + std::to_string(a.side_by_side));
    }
    const double mid = 0.5 * (left + right), half = 0.5 * a.side_by_side;
    opp_s = ego_s;
    ego_d = a.ego_right ? mid - half : mid + half;
    opp_d = a.ego_right ? mid + half : mid - half;
  }
  const CarStart starts[2] = {Race::OnLine(line, ego_s, ego_d, a.v0), Race::OnLine(line, opp_s, opp_d, a.v0)};
  const RaceSnapshot start = race.Start(starts, a.seed);
  RolloutConfig cfg;
  cfg.duration = a.duration;
  cfg.lidar_hz = a.lidar_hz;
  cfg.tau_max = a.tau_max;
  cfg.record_every = 2;
  // An opponent of another kind (--opp-planner): the Frenet planner, which sees the ego, on the
  // planners' line (FrenetLine), or pure pursuit, blind to it, on the line the race stage's unseen
  // opponents follow (the pure-pursuit demo's: moved 0.45 m from walls where the corridor allows).
  const RaceLine other_line = a.opp_planner == "frenet"    ? FrenetLine(track, vehicle)
                              : a.opp_planner == "pursuit" ? DriveLine(track, vehicle, SoloLapsOptions{}.profile,
                                                                       SoloLapsOptions{}.min_clearance)
                                                           : RaceLine{};
  std::unique_ptr<FrenetPlanner> frenet;
  std::unique_ptr<PurePursuit> pursuit;
  if (a.opp_planner == "frenet") {
    FrenetConfig fc;
    fc.speed_scale = a.opp_speed_scale;
    frenet = std::make_unique<FrenetPlanner>(track, other_line, vehicle, fc);
    cfg.frenet[1] = frenet.get();
  } else if (a.opp_planner == "pursuit") {
    PurePursuitConfig pp;
    pp.model = true;
    pp.vehicle = vehicle;
    pp.delay = vehicle.steer_delay_steps * WorldOptions{}.dt;
    pp.speed_scale = a.opp_speed_scale;
    pursuit = std::make_unique<PurePursuit>(other_line, pp);
    cfg.pursuit[1] = pursuit.get();
  }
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
  j["opp_planner"] = a.opp_planner;
  j["start"] = {{"ego_s", ego_s}, {"ego_d", ego_d}, {"opp_s", opp_s}, {"opp_d", opp_d}};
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
  app->add_option("--ego", a->ego, "Agent YAML of the ego car (gamma, w_mc, w_al, w_hys, w_do, w_co, w_v1, w_v2)");
  app->add_option("--ego-racer", a->racer.ego_racer, "The ego is a run's online game-theoretic racer: its racer bundle "
                  "(RUN/model/racer.gtosracer); it starts side by side at --ego-s and decides every segment");
  app->add_option("--pull", a->racer.pull, "As --ego-racer, the bundle pulled from the DDS bus under this name "
                  "(gtos-trainer --watch publishes 'racer')");
  app->add_option("--run", a->racer.run, "--pull: from this run id's partition (default: any run)");
  app->add_option("--pull-timeout", a->racer.timeout_s, "--pull: seconds to wait for the bundle")
      ->capture_default_str()
      ->check(cli::PullTimeout());
  app->add_option("--pull-sha256", a->racer.pull_sha256, "--pull: accept only the bundle of this SHA-256");
  app->add_option("--opp-racer", a->racer.opp_racer, "With --ego-racer/--pull: the opponent is another run's racer (its bundle)");
  app->add_option("--decisions", a->racer.decisions, "Racer: decisions per race (0: the bundle's)")->capture_default_str()
      ->check(CLI::Range(0, 6));
  app->add_option("--ego-start", a->racer.ego_start, "Racer: start at this Pareto point of its population (index)")
      ->capture_default_str();
  app->add_option("--opp-start", a->racer.opp_start, "--opp-racer: its start Pareto point (index)")->capture_default_str();
  app->add_option("--lateral", a->racer.lateral_m, "Racer: each car this far left/right of the planner line at the start (m)")
      ->capture_default_str()->check(cli::FiniteRange(0.0, 3.0));
  app->add_option("--opp", a->opp, "Agent YAML of the opponent (with --opp-planner lattice)");
  app->add_option("--opp-planner", a->opp_planner, "The opponent's planner: lattice (an agent YAML, --opp), "
                  "frenet (the Frenet-frame sampling planner on the planner line, which sees the ego) or pursuit "
                  "(pure pursuit on the demo's line, blind to the ego: the race stage's unseen opponent)")
      ->check(CLI::IsMember({"lattice", "frenet", "pursuit"}))->capture_default_str();
  app->add_option("--opp-speed-scale", a->opp_speed_scale, "frenet / pursuit opponent: scale of its line's speed profile")
      ->check(cli::FiniteRange(0.1, 1.5))->capture_default_str();
  app->add_option("--duration", a->duration, "Race length (s)")->check(cli::FiniteRange(0.01, 3600.0))->capture_default_str();
  app->add_flag("--json", a->json, "Print one JSON object: per car progress_m, collision, f_agg, f_res; overtakes");
  app->add_option("--render", a->render, "PNG of both paths on the map");
  app->add_option("--video", a->video, "MJPG AVI of the race (map, cars, chosen paths, candidates faint)");
  app->add_option("--side-by-side", a->side_by_side, "Start both cars on the start line --ego-s, this far "
                  "apart (m, centre to centre) around the middle of the corridor (--ego-d/--opp-s/--opp-d ignored)")
      ->check(cli::FiniteRange(0.0, 10.0));
  app->add_flag("--ego-right", a->ego_right, "Side by side: the ego on the right (default: on the left)");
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

namespace {
// Car 0's laps, collision and path of a solo rollout (`gtos sim --agent` / `--frenet`).
SoloAgentResult SoloResultOf(const RolloutResult& r, const RaceLine& line) {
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

// One car alone, standing on `line` at start_s: the lattice planner with `agent`, or `frenet`
// when given (then `agent` is unused).
SoloAgentResult RunSolo(const TrackModel& track, const RaceLine& line, const AgentParams& agent,
                        const FrenetPlanner* frenet, int laps, double start_s, double time_limit, std::uint64_t seed) {
  const VehicleParams vehicle;
  const SpiralLut& lut = SharedSpiralLut({}, &LogToStderr);
  Race race(track, line, lut, vehicle);
  const CarStart start = Race::OnLine(line, start_s, 0.0, 0.0);
  const RaceSnapshot snap = race.Start(std::span<const CarStart>(&start, 1), seed);
  RolloutConfig cfg;
  cfg.duration = time_limit > 0.0 ? time_limit : laps * track.length() / 2.0 + 10.0;
  cfg.stop_after_laps = laps;
  cfg.record_every = 2;
  cfg.lidar_hz = 0.5;  // f_res is not needed here; keep scans rare
  cfg.frenet[0] = frenet;
  const RolloutResult r = race.Run(snap, std::span<const AgentParams>(&agent, 1), cfg);
  return SoloResultOf(r, line);
}

}  // namespace

SoloAgentResult RunSoloAgent(const TrackModel& track, const std::string& agent_file, int laps,
                             double start_s, double time_limit, std::uint64_t seed) {
  const AgentParams agent = LoadAgentParams(agent_file);
  return RunSolo(track, PlannerLine(track, VehicleParams{}), agent, nullptr, laps, start_s, time_limit, seed);
}

SoloAgentResult RunSoloFrenet(const TrackModel& track, int laps, double start_s, double time_limit,
                              std::uint64_t seed, double speed_scale) {
  const VehicleParams vehicle;
  const RaceLine line = FrenetLine(track, vehicle);
  FrenetConfig fc;
  fc.speed_scale = speed_scale;
  const FrenetPlanner planner(track, line, vehicle, fc);
  return RunSolo(track, line, AgentParams{}, &planner, laps, start_s, time_limit, seed);
}

}  // namespace gtos::cli
