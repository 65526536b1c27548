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
#include "common/core/install_dirs.h"
#include "common/report/replay_figure.h"
#include "common/tasks/race_task.h"
#include "common/viz/map_canvas.h"
#include "common/io/hash_manifest.h"
#include "cli/commands.h"
#include "cli/outputs.h"
#include "cli/race_video.h"

namespace gtos::cli {
namespace {

namespace fs = std::filesystem;

struct ReplayArgs {
  std::string run_dir, model, render, video, track, deploy = DefaultDeployDir().string();
  int start = 0;
  bool json = false;
};

nlohmann::json RaceJson(const objective::OnlineRaceResult& r) {
  nlohmann::json j;
  j["gap_m"] = r.gap_m;
  j["win"] = r.win();
  j["collision"] = r.collision;
  j["segments_played"] = r.segments_played;
  j["segment_end_s"] = r.segment_end_s;
  nlohmann::json actions = nlohmann::json::array(), ego = nlohmann::json::array(), opp = nlohmann::json::array();
  for (int a : r.ego.actions) actions.push_back(objective::ActionName(a));
  for (const auto& v : r.ego.v) ego.push_back({v.v[0], v.v[1]});
  for (const auto& v : r.ego.opp_located) opp.push_back({v.v[0], v.v[1]});
  j["actions"] = actions;
  j["ego_v"] = ego;
  j["opp_located_v"] = opp;
  j["predicted_regret"] = r.ego.predicted;
  j["segment_gap_m"] = r.segment_gap;
  return j;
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
  if (!a.render.empty()) report::RenderRaceReplay(r, TrackModel::Load(r.track_dir), a.render);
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
