// `gtos race --ego-racer BUNDLE | --pull NAME`: the online game-theoretic racer of a run (its racer
// bundle: the regret model, the population F⁻¹ inverts over, the Objective Space's scales and the
// game's shape) on any track, against a lattice-planner agent (--opp), another racer
// (--opp-racer) or a planner of another kind (--opp-planner frenet|pursuit). Both cars start
// side by side on the start line; the racer observes the first segment, then decides at every
// segment boundary. Each decision is printed (the located opponent, the predicted regret of each
// action, the action, the new V and θ) and drawn in the picture and the video. The race stage
// runs the same racer code (common/objective/online_racer.h).
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/control/solo_laps.h"
#include "common/core/error.h"
#include "common/dds/dds.h"
#include "common/dds/model_topic.h"
#include "common/io/safe_path.h"
#include "common/objective/race_world.h"
#include "common/objective/racer_bundle.h"
#include "common/planner/frenet_planner.h"
#include "common/sim/collision.h"
#include "common/viz/map_canvas.h"
#include "cli/race_video.h"
#include "cli/pull.h"
#include "cli/racer_race.h"

namespace gtos::cli {
namespace {

objective::RacerBundle LoadBundle(const RacerRaceArgs& a) {
  if (!a.ego_racer.empty()) return objective::LoadRacerBundle(a.ego_racer);
  PullSpec spec;
  spec.name = a.pull;
  spec.run = a.run;
  spec.sha256 = a.pull_sha256;
  spec.timeout_s = a.timeout_s;
  spec.racer_only = true;
  const dds::Model m = PullChecked(spec);  // a racer bundle that decodes and passes every range check
  return objective::DecodeRacerBundle(m.blob, "model '" + io::PrintableName(a.pull) + "' (pulled)");
}

nlohmann::json V(const game::ObjectivePoint& v) { return {v.v[0], v.v[1]}; }

nlohmann::json Trace(const objective::RacerTrace& t, const objective::ObjectiveSpace& space) {
  nlohmann::json decisions = nlohmann::json::array();
  for (std::size_t k = 0; k < t.actions.size(); ++k) {
    const int id = t.inverse_ids[k + 1];
    decisions.push_back({{"decision", k + 1},
                         {"located_opponent_v", V(t.opp_located[k])},
                         {"predicted_regret", t.predicted[k]},
                         {"action", objective::ActionName(t.actions[k])},
                         {"v", V(t.v[k + 1])},
                         {"population_id", id},
                         {"theta", space.population().archive[id].theta}});
  }
  return {{"start_v", t.v.empty() ? nlohmann::json(nullptr) : V(t.v.front())},
          {"start_population_id", t.inverse_ids.empty() ? -1 : t.inverse_ids.front()},
          {"decisions", decisions}};
}

}  // namespace

int RunRacerRace(const RacerRaceArgs& a) {
  if (a.ego_racer.empty() == a.pull.empty()) throw Error("race: give --ego-racer FILE or --pull NAME (one of them)");
  const int opponents = (!a.opp.empty()) + (!a.opp_racer.empty()) + (a.opp_planner != "lattice");
  if (opponents != 1) {
    throw Error("race: give one opponent: --opp AGENT.yaml, --opp-racer BUNDLE or --opp-planner frenet|pursuit");
  }
  objective::Racer ego(LoadBundle(a));
  std::unique_ptr<objective::Racer> opp_racer;
  if (!a.opp_racer.empty()) opp_racer = std::make_unique<objective::Racer>(objective::LoadRacerBundle(a.opp_racer));
  const objective::RaceWorld world(a.track, {});
  const TrackModel& track = world.track;
  objective::OnlineRaceConfig cfg = ego.bundle().race;
  if (a.decisions > 0) cfg.decisions = a.decisions;
  cfg.rollout.record_every = 2;
  if (opp_racer) {
    const auto& o = opp_racer->bundle().race;
    if (o.game.num_segments != cfg.game.num_segments || o.game.horizon_s != cfg.game.horizon_s ||
        o.features != cfg.features) {
      throw Error("race: --opp-racer was trained for another game shape (segments, horizon or features) than --ego-racer");
    }
  }
  // Side by side on the start line (the paper's start), the ego on the left unless --ego-right.
  const double d = a.ego_right ? -a.lateral_m : a.lateral_m;
  // The first start line from --start-s on (0.5 m steps, at most one lap) with room for both cars
  // (footprints grown by 0.1 m clear of the walls), as the race stage draws its lines.
  auto clear = [&](const CarStart& c) {
    OrientedBox box{c.x, c.y, c.yaw, world.vehicle.length + 0.2, world.vehicle.width + 0.2};
    return !BoxHitsMap(track.map(), box);
  };
  double start_s = a.start_s;
  CarStart starts[2];
  for (int k = 0;; ++k) {
    start_s = a.start_s + 0.5 * k;
    if (0.5 * k > world.line.line.length()) {
      throw Error("race: no start line on " + track.name() + " has room for two cars ±" + std::to_string(a.lateral_m) +
                  " m from the planner line (lower --lateral)");
    }
    const double v0 = std::min(a.v0, world.line.SpeedAt(start_s));
    starts[0] = Race::OnLine(world.line, start_s, d, v0);
    starts[1] = Race::OnLine(world.line, start_s, -d, v0);
    if (clear(starts[0]) && clear(starts[1])) break;
  }
  if (start_s != a.start_s) {
    std::fprintf(stderr, "race: no room for two cars side by side at --start-s %.1f; starting at s = %.1f m\n", a.start_s,
                 start_s);
  }
  Race race = world.NewRace();
  const RaceSnapshot start = race.Start(starts, a.seed);
  objective::OpponentSpec opp;
  std::unique_ptr<FrenetPlanner> frenet;
  std::unique_ptr<PurePursuit> pursuit;
  RaceLine other_line;
  if (!a.opp.empty()) {
    opp.theta = LoadAgentParams(a.opp);
  } else if (opp_racer) {
    opp.racer = opp_racer->policy();
    opp.racer_v0 = opp_racer->ParetoStart(a.opp_start);
  } else if (a.opp_planner == "frenet") {
    other_line = FrenetLine(track, world.vehicle);
    FrenetConfig fc;
    fc.speed_scale = a.opp_speed_scale;
    frenet = std::make_unique<FrenetPlanner>(track, other_line, world.vehicle, fc);
    opp.frenet = frenet.get();
  } else {
    other_line = DriveLine(track, world.vehicle, SoloLapsOptions{}.profile, SoloLapsOptions{}.min_clearance);
    PurePursuitConfig pp;
    pp.model = true;
    pp.vehicle = world.vehicle;
    pp.delay = world.vehicle.steer_delay_steps * WorldOptions{}.dt;
    pp.speed_scale = a.opp_speed_scale;
    pursuit = std::make_unique<PurePursuit>(other_line, pp);
    opp.pursuit = pursuit.get();
  }
  objective::OnlineRacer racer(&race, ego.policy(), cfg);
  const game::ObjectivePoint v0_ego = ego.ParetoStart(a.ego_start);
  const objective::OnlineRaceResult r = racer.Run(start, v0_ego, opp);
  if (!a.video.empty()) {
    // The same race again (a pure function of its inputs) with a frame every 40 ms and the
    // decisions as captions from the moment each was taken.
    RaceVideoWriter video(track, a.video);
    const double seg = cfg.game.segment_seconds();
    const StepObserver observer = [&](const World& w, const RaceSnapshot& s, const PlannerScratch& sc) {
      const auto k = static_cast<std::size_t>(std::floor((w.state().time + 1e-9) / seg));
      video.SetCaption(k >= 1 && k - 1 < r.ego.actions.size() ? objective::DecisionCaption(r.ego, k - 1) : "observing the opponent");
      video.Frame(w, s, sc);
    };
    Race again = world.NewRace();
    objective::OnlineRacer replay(&again, ego.policy(), cfg);
    const objective::OnlineRaceResult r2 = replay.Run(again.Start(starts, a.seed), v0_ego, opp, observer);
    if (r2.segment_gap != r.segment_gap) throw Error("race: the replay for the video differs from the race (a bug)");
    video.Finish();  // renamed into place only now: a failed race leaves no video
  }
  if (!a.render.empty()) {
    MapCanvas canvas(track);
    canvas.DrawPolyline(world.line.line.x(), world.line.line.y(), {170, 170, 255}, 1, true);
    const Rgb colors[2] = {{220, 40, 40}, {40, 90, 220}};
    for (int i = 0; i < 2; ++i) {
      std::vector<double> x, y;
      for (const PoseSample& p : r.trajectories[static_cast<std::size_t>(i)]) {
        x.push_back(p.x);
        y.push_back(p.y);
      }
      canvas.DrawPolyline(x, y, colors[i], 3, false);
      if (!x.empty()) canvas.DrawMarker(x.back(), y.back(), colors[i], 6);
    }
    for (std::size_t k = 0; k < r.ego.actions.size() && k < r.segment_end_s.size(); ++k) {  // decision points
      const PoseSample* best = nullptr;
      for (const PoseSample& p : r.trajectories[0]) {
        if (!best || std::abs(p.t - r.segment_end_s[k]) < std::abs(best->t - r.segment_end_s[k])) best = &p;
      }
      if (best) canvas.DrawMarker(best->x, best->y, {0, 0, 0}, 4);
      canvas.DrawText(objective::DecisionCaption(r.ego, k), static_cast<int>(k) + 1);
    }
    canvas.DrawLegendEntry("GT racer", colors[0], 0);
    canvas.DrawLegendEntry("opponent", colors[1], 1);
    canvas.DrawLegendEntry("decisions", {0, 0, 0}, 2);
    char buf[200];
    std::snprintf(buf, sizeof buf, "%s, %d segments of %.1f s: gap %+.2f m%s", track.name().c_str(), r.segments_played,
                  cfg.game.segment_seconds(), r.gap_m, r.collision ? " (collision)" : "");
    canvas.DrawText(buf, 0);
    canvas.Save(a.render);
  }
  nlohmann::json j = {{"track", track.name()},
                      {"racer_run_id", ego.bundle().run_id},
                      {"opponent", !a.opp.empty() ? "agent " + a.opp : opp_racer ? "racer " + a.opp_racer : a.opp_planner},
                      {"start", {{"s_m", start_s}, {"ego_lateral_m", d}}},
                      {"segments_played", r.segments_played},
                      {"segment_s", cfg.game.segment_seconds()},
                      {"segment_gap_m", r.segment_gap},
                      {"gap_m", r.gap_m},
                      {"win", r.win()},
                      {"collision", r.collision},
                      {"ego", Trace(r.ego, ego.space())}};
  if (opp_racer) j["opp"] = Trace(r.opp, opp_racer->space());
  if (a.json) {
    std::printf("%s\n", j.dump().c_str());
  } else {
    for (std::size_t k = 0; k < r.ego.actions.size(); ++k) {
      std::fprintf(stderr, "gtos race: %s; predicted regret", objective::DecisionCaption(r.ego, k).c_str());
      for (float p : r.ego.predicted[k]) std::fprintf(stderr, " %.3f", p);
      std::fprintf(stderr, "\n");
    }
    std::printf("%s\n", j.dump(2).c_str());
  }
  return 0;
}

}  // namespace gtos::cli
