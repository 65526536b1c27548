// `gtos race-replay`: one start of a run's race stage replayed exactly (common/tasks/race_task.h:
// ReplayRaceStart) — the game-theoretic ego's race and the non-GT ego's from the same snapshot —
// drawn on the map with the GT ego's decisions, as a video of the GT race, and as JSON.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/config/run_config.h"
#include "common/core/error.h"
#include "common/tasks/race_task.h"
#include "common/viz/map_canvas.h"
#include "common/io/hash_manifest.h"
#include "worker/cli/commands.h"
#include "worker/cli/outputs.h"
#include "worker/cli/race_video.h"

namespace gtos::cli {
namespace {

namespace fs = std::filesystem;

struct ReplayArgs {
  std::string run_dir, model, render, video, track, deploy = GTOS_DEPLOY_DIR;
  int start = 0;
  bool json = false;
};

const char* ActionName(int a) {
  static const char* kNames[] = {"f_agg+eps", "f_agg-eps", "f_res+eps", "f_res-eps"};
  return a >= 0 && a < 4 ? kNames[a] : "?";
}

nlohmann::json RaceJson(const objective::OnlineRaceResult& r) {
  nlohmann::json j;
  j["gap_m"] = r.gap_m;
  j["win"] = r.win();
  j["collision"] = r.collision;
  j["segments_played"] = r.segments_played;
  j["segment_end_s"] = r.segment_end_s;
  nlohmann::json actions = nlohmann::json::array(), ego = nlohmann::json::array(), opp = nlohmann::json::array();
  for (int a : r.ego.actions) actions.push_back(ActionName(a));
  for (const auto& v : r.ego.v) ego.push_back({v.v[0], v.v[1]});
  for (const auto& v : r.ego.opp_located) opp.push_back({v.v[0], v.v[1]});
  j["actions"] = actions;
  j["ego_v"] = ego;
  j["opp_located_v"] = opp;
  j["predicted_regret"] = r.ego.predicted;
  j["segment_gap_m"] = r.segment_gap;
  return j;
}

// A square window around every pose of both races (a race covers a few corners, not the track).
std::unique_ptr<MapCanvas> RaceWindow(const tasks::RaceReplay& r, const TrackModel& track) {
  double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
  for (const auto* race : {&r.gt, &r.non_gt}) {
    for (const auto& car : race->trajectories) {
      for (const PoseSample& p : car) {
        x0 = std::min(x0, p.x);
        x1 = std::max(x1, p.x);
        y0 = std::min(y0, p.y);
        y1 = std::max(y1, p.y);
      }
    }
  }
  if (x0 > x1) return std::make_unique<MapCanvas>(track);
  const double half = 0.5 * std::max(x1 - x0, y1 - y0) + 4.0;
  return std::make_unique<MapCanvas>(track, 0.5 * (x0 + x1), 0.5 * (y0 + y1), half, 1100);
}

void Render(const tasks::RaceReplay& r, const TrackModel& track, const std::string& path) {
  const std::unique_ptr<MapCanvas> window = RaceWindow(r, track);
  MapCanvas& canvas = *window;
  const Rgb gt{220, 40, 40}, non_gt{240, 150, 20}, opp{40, 90, 220};
  auto draw = [&](const std::vector<PoseSample>& poses, Rgb color, int width) {
    std::vector<double> x, y;
    for (const PoseSample& p : poses) {
      x.push_back(p.x);
      y.push_back(p.y);
    }
    canvas.DrawPolyline(x, y, color, width, false);
    if (!x.empty()) canvas.DrawMarker(x.back(), y.back(), color, 6);
  };
  draw(r.non_gt.trajectories[0], non_gt, 2);
  draw(r.gt.trajectories[1], opp, 2);
  draw(r.gt.trajectories[0], gt, 3);
  // The GT ego's decision points: its pose at the end of each segment before a decision.
  const auto& poses = r.gt.trajectories[0];
  for (std::size_t d = 0; d < r.gt.ego.actions.size() && d < r.gt.segment_end_s.size(); ++d) {
    const double t = r.gt.segment_end_s[d];
    const PoseSample* best = nullptr;
    for (const PoseSample& p : poses) {
      if (!best || std::abs(p.t - t) < std::abs(best->t - t)) best = &p;
    }
    if (best) canvas.DrawMarker(best->x, best->y, {0, 0, 0}, 4);
  }
  canvas.DrawLegendEntry("GT ego", gt, 0);
  canvas.DrawLegendEntry("non-GT ego", non_gt, 1);
  canvas.DrawLegendEntry("opponent (GT race)", opp, 2);
  canvas.DrawLegendEntry("GT decisions", {0, 0, 0}, 3);
  char buf[240];
  std::snprintf(buf, sizeof(buf), "start %d vs %s #%d, ego %s: GT gap %+.2f m%s, non-GT gap %+.2f m%s", r.start,
                r.opponent_kind.c_str(), r.opp_id, r.side == 1 ? "ahead" : "behind", r.gt.gap_m,
                r.gt.collision ? " (collision)" : "", r.non_gt.gap_m, r.non_gt.collision ? " (collision)" : "");
  canvas.DrawText(buf, 0);
  std::string acts = "GT decisions:";
  for (std::size_t d = 0; d < r.gt.ego.actions.size(); ++d) {
    acts += " ";
    acts += std::to_string(d + 1) + ". " + ActionName(r.gt.ego.actions[d]);
  }
  canvas.DrawText(acts, 1);
  canvas.Save(path);
}

int RunReplay(const ReplayArgs& a) {
  const fs::path run(a.run_dir);
  std::error_code ec;
  // The run directory's files are checked against the hashes the run recorded before they are
  // used: config.yaml against config.sha256, population.csv against hashes.sha256.
  const fs::path config_yaml = run / "config.yaml";
  if (!fs::exists(config_yaml, ec)) throw Error(config_yaml.string() + ": not found (is " + a.run_dir + " a run directory?)");
  io::VerifyAgainstSha256File(config_yaml, run / "config.sha256", "rerun gtos-coordinator on this run directory with its config");
  const config::RunConfig config = config::LoadConfig(config_yaml);
  io::VerifyFileHash(run, "population.csv", "rerun --stages synthesize on this run directory");
  const fs::path track_dir = config::ResolveTrack(a.track.empty() ? config.run.track : a.track, a.deploy);
  const fs::path model = a.model.empty() ? run / "model" / "regret_mlp.gtosnn" : fs::path(a.model);
  if (!fs::exists(model, ec)) throw Error(model.string() + ": not found (run the train stage first, or give --model)");
  std::vector<fs::path> inputs = TrackInputs(track_dir);
  for (const fs::path& f : {config_yaml, run / "config.sha256", run / "population.csv", run / io::kHashManifest, model}) {
    inputs.push_back(f);
  }
  CheckOutputs({{"--render", a.render}, {"--video", a.video}}, inputs);
  std::unique_ptr<TrackModel> track_for_video;
  std::unique_ptr<RaceVideoWriter> video;
  StepObserver observer;
  if (!a.video.empty()) {
    track_for_video = std::make_unique<TrackModel>(TrackModel::Load(track_dir));
    video = std::make_unique<RaceVideoWriter>(*track_for_video, a.video);
    observer = [&](const World& w, const RaceSnapshot& s, const PlannerScratch& sc) { video->Frame(w, s, sc); };
  }
  const tasks::RaceReplay r =
      tasks::ReplayRaceStart(config, run / "population.csv", track_dir, {}, model, a.start, 2, observer);
  if (video) video->Finish();
  if (!a.render.empty()) Render(r, TrackModel::Load(r.track_dir), a.render);
  nlohmann::json j;
  j["start"] = r.start;
  j["opponent_kind"] = r.opponent_kind;
  j["ego_id"] = r.ego_id;
  j["opp_id"] = r.opp_id;
  j["side"] = r.side == 1 ? "ego ahead" : "ego behind";
  j["start_s_m"] = r.start_s;
  j["gt"] = RaceJson(r.gt);
  j["non_gt"] = RaceJson(r.non_gt);
  std::printf("%s\n", a.json ? j.dump().c_str() : j.dump(2).c_str());
  return 0;
}

}  // namespace

std::function<int()> RegisterRaceReplay(CLI::App* app) {
  auto a = std::make_shared<ReplayArgs>();
  app->add_option("--run", a->run_dir, "Run directory with config.yaml, population.csv and the model")->required();
  app->add_option("--start", a->start, "Which start of the race stage: the 0-based row of RUN/race*/games.csv")
      ->required()
      ->check(CLI::NonNegativeNumber);
  app->add_option("--model", a->model, "Regret model (default RUN/model/regret_mlp.gtosnn)");
  app->add_option("--track", a->track, "A start of the race stage on this track (--race-track of gtos-coordinator)");
  app->add_option("--render", a->render, "PNG: both egos' paths, the opponent's, the GT decision points");
  app->add_option("--video", a->video, "MJPG AVI of the GT ego's race");
  app->add_option("--deploy-dir", a->deploy, "Where shipped tracks live (run.track by name)")->capture_default_str();
  app->add_flag("--json", a->json, "Print the JSON on one line");
  return [a] { return RunReplay(*a); };
}

}  // namespace gtos::cli
