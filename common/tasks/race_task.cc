#include "common/tasks/race_task.h"

#include <algorithm>
#include <memory>

#include <nlohmann/json.hpp>

#include "common/config/seeds.h"
#include "common/control/solo_laps.h"
#include "common/core/error.h"
#include "common/core/random.h"
#include "common/game/features.h"
#include "common/io/bytes.h"
#include "common/jobs/runtime.h"
#include "common/objective/inverse_map.h"
#include "common/tasks/enumerate_task.h"

namespace gtos::tasks {
namespace fs = std::filesystem;

namespace {

std::string ModelLayoutHash(const game::ObjectiveGameConfig& g) {
  return nn::FeatureLayoutHash(game::FeatureLayout(g).Names());
}

std::uint64_t RaceStream(std::uint64_t run_seed) { return config::StageSeed(run_seed, config::StageStream::kRace); }

}  // namespace

RaceModel::RaceModel(const config::RunConfig& config, const fs::path& population_csv, const fs::path& track_dir,
                     const fs::path& lut_path, const fs::path& model_path)
    : g(GameConfigOf(config.enumerate)),
      kinds(config::RaceOpponentKinds(config.race)),
      pop(objective::ReadPopulation(population_csv)),
      world(track_dir, lut_path),
      unseen_line(DriveLine(world.track, world.vehicle, SoloLapsOptions{}.profile, SoloLapsOptions{}.min_clearance)),
      model(nn::LoadModel(model_path, ModelLayoutHash(g))),
      seed(config.run.seed),
      gap_m(config.enumerate.gap_m),
      start_speed(config.enumerate.start_speed_mps) {
  const config::RaceSection& r = config.race;
  online.game = g;
  online.population_segment_s = config.synthesize.segment_s;
  online.rollout.lidar_hz = config.enumerate.lidar_hz;
  online.rollout.tau_max = config.synthesize.tau_max_s;
  const std::uint64_t stage = RaceStream(seed);
  for (int l = 0; l < r.lines; ++l) {
    Rng rng(DeriveSeed(stage, static_cast<std::uint64_t>(l)));
    line_s.push_back(rng.Uniform(0.0, world.line.line.length()));
  }
  const int n_opp = static_cast<int>(pop.dpp2.size());
  for (int j = 0; j < n_opp; ++j) {  // the random opponents: one θ of P_all per variant
    Rng rng(DeriveSeed(stage, 0x4A4D0000ULL + static_cast<std::uint64_t>(j)));
    random_opp.push_back(static_cast<int>(rng.Uniform(0.0, 1.0) * pop.archive.size()) % pop.archive.size());
  }
  // The unseen opponents: pure pursuit with the vehicle-model steering of the line the
  // pure-pursuit demo drives (the race line moved 0.45 m from walls where the corridor allows;
  // the planner line passes 0.16 m from wall cells in places), speed scales evenly over
  // [0.8, 1.0] (one per opponent variant).
  PurePursuitConfig pp;
  pp.model = true;
  pp.vehicle = world.vehicle;
  pp.delay = world.vehicle.steer_delay_steps * WorldOptions{}.dt;
  unseen.reserve(static_cast<std::size_t>(n_opp));
  for (int j = 0; j < n_opp; ++j) {
    pp.speed_scale = n_opp > 1 ? 0.8 + 0.2 * j / (n_opp - 1) : 0.9;
    unseen.emplace_back(unseen_line, pp);
  }
  int pairings = 0;
  for (int k = 0; k < static_cast<int>(kinds.size()); ++k) {
    for (int i = 0; i < static_cast<int>(pop.dpp1.size()); ++i) {
      for (int j = 0; j < n_opp; ++j) {
        if (r.max_pairings > 0 && pairings >= r.max_pairings * static_cast<int>(kinds.size())) break;
        ++pairings;
        for (int side = 0; side < r.sides; ++side) {
          for (int l = 0; l < r.lines; ++l) starts.push_back({k, i, j, side, l});
        }
      }
    }
  }
}

int RaceModel::OpponentId(const RaceStart& t) const {
  if (Kind(t) == "unseen") return -1;
  return Kind(t) == "non_gt" ? pop.dpp2[static_cast<std::size_t>(t.opp)] : random_opp[static_cast<std::size_t>(t.opp)];
}

const PurePursuit* RaceModel::OpponentPursuit(const RaceStart& t) const {
  return Kind(t) == "unseen" ? &unseen[static_cast<std::size_t>(t.opp)] : nullptr;
}

AgentParams RaceModel::Theta(int id) const { return objective::ThetaOf(pop.archive[id]); }

// ---- the result codec ----

namespace {

constexpr std::uint32_t kRaceTag = 0x52434531;  // "RCE1"

void PutRace(io::ByteWriter& w, const objective::OnlineRaceResult& r) {
  w.Put<double>(r.gap_m);
  w.Put<std::uint8_t>(r.collision ? 1 : 0);
  w.Put<std::int32_t>(r.segments_played);
  std::vector<std::int32_t> actions(r.actions.begin(), r.actions.end());
  w.PutVector(actions);
  std::vector<double> v;
  for (const auto& p : r.ego_v) v.insert(v.end(), {p.v[0], p.v[1]});
  w.PutVector(v);
  v.clear();
  for (const auto& p : r.opp_located) v.insert(v.end(), {p.v[0], p.v[1]});
  w.PutVector(v);
}

objective::OnlineRaceResult GetRace(io::ByteReader& rd) {
  objective::OnlineRaceResult r;
  r.gap_m = rd.Get<double>();
  const auto c = rd.Get<std::uint8_t>();
  if (c > 1) throw Error("race result: collision flag " + std::to_string(c));
  r.collision = c == 1;
  r.segments_played = rd.Get<std::int32_t>();
  for (int a : rd.GetVector<std::int32_t>()) r.actions.push_back(a);
  auto points = [](const std::vector<double>& v) {
    if (v.size() % 2 != 0) throw Error("race result: odd number of V coordinates");
    std::vector<game::ObjectivePoint> out;
    for (std::size_t i = 0; i < v.size(); i += 2) out.push_back({{v[i], v[i + 1], 0, 0}});
    return out;
  };
  r.ego_v = points(rd.GetVector<double>());
  r.opp_located = points(rd.GetVector<double>());
  return r;
}

}  // namespace

std::string EncodeRaceOutcome(const RaceOutcome& o) {
  io::ByteWriter w;
  w.Put(kRaceTag);
  PutRace(w, o.gt);
  PutRace(w, o.non_gt);
  return w.Take();
}

RaceOutcome DecodeRaceOutcome(std::string_view bytes) {
  io::ByteReader rd(bytes, "race.h2h result");
  if (rd.Get<std::uint32_t>() != kRaceTag) throw Error("race.h2h result: wrong record type or format version");
  RaceOutcome o;
  o.gt = GetRace(rd);
  o.non_gt = GetRace(rd);
  rd.ExpectEnd();
  return o;
}

// ---- the worker side ----

namespace {

// Both races of start t: the GT ego's (with `observer`) and the non-GT ego's, from one snapshot.
RaceOutcome PlayStart(const RaceModel& m, Race* race, objective::OnlineRacer* gt, objective::OnlineRacer* non_gt,
                      std::uint32_t t, const StepObserver& observer = {}) {
  if (t >= m.starts.size()) {
    throw Error("race start " + std::to_string(t) + " out of range (" + std::to_string(m.starts.size()) + " starts)");
  }
  const RaceStart& task = m.starts[t];
  const double s = m.line_s[static_cast<std::size_t>(task.line)];
  const double s_ego = task.side == 1 ? s + m.gap_m : s, s_opp = task.side == 1 ? s : s + m.gap_m;
  const CarStart starts[2] = {m.world.StartOnLine(s_ego, m.start_speed), m.world.StartOnLine(s_opp, m.start_speed)};
  const RaceSnapshot start = race->Start(starts, DeriveSeed(RaceStream(m.seed), 0x52430000ULL + t));
  const game::ObjectivePoint v0 = m.V(m.pop.dpp1[static_cast<std::size_t>(task.ego)]);
  const int opp_id = m.OpponentId(task);
  const AgentParams opp = opp_id >= 0 ? m.Theta(opp_id) : AgentParams{};  // unseen: θ unused
  const PurePursuit* pursuit = m.OpponentPursuit(task);
  RaceOutcome o;
  o.gt = gt->Run(start, v0, opp, observer, pursuit);
  o.non_gt = non_gt->Run(start, v0, opp, {}, pursuit);
  return o;
}

// One thread's share: its own Race (the mutable simulator) and predictor.
class RaceRunner : public jobs::TaskRunner {
 public:
  RaceRunner(const RaceModel& m, const objective::OnlineRaceConfig& online)
      : m_(m),
        race_(m.world.NewRace()),
        predictor_(m.model, m.g.num_actions()),
        gt_(&race_, &m.pop.archive, online, &predictor_),
        non_gt_(&race_, &m.pop.archive, online, nullptr) {}
  explicit RaceRunner(const RaceModel& m) : RaceRunner(m, m.online) {}

  std::string Run(std::string_view payload) override {
    return EncodeRaceOutcome(PlayStart(m_, &race_, &gt_, &non_gt_, jobs::DecodeTaskIndex(payload)));
  }
  RaceOutcome Play(std::uint32_t t, const StepObserver& observer) {
    return PlayStart(m_, &race_, &gt_, &non_gt_, t, observer);
  }

 private:
  const RaceModel& m_;
  Race race_;
  nn::Predictor predictor_;
  objective::OnlineRacer gt_, non_gt_;
};

class RaceContext : public jobs::JobContext {
 public:
  RaceContext(const config::RunConfig& config, const fs::path& population, const fs::path& track_dir,
              const fs::path& lut, const fs::path& model)
      : model_(config, population, track_dir, lut, model) {}
  std::unique_ptr<jobs::TaskRunner> NewRunner() const override { return std::make_unique<RaceRunner>(model_); }

 private:
  RaceModel model_;
};

std::unique_ptr<jobs::JobContext> MakeContext(const std::string& spec, const jobs::AssetLocator& assets,
                                              const jobs::JobEnvironment& env) {
  const nlohmann::json j = nlohmann::json::parse(spec, nullptr, false);
  for (const char* k : {"config", "track_dir", "population", "model"}) {
    if (j.is_discarded() || !j.is_object() || !j.contains(k) || !j[k].is_string()) {
      throw Error("race job spec: expected {\"config\", \"track_dir\", \"population\", \"model\"} strings");
    }
  }
  const config::RunConfig config = config::ParseConfig(j["config"].get<std::string>(), "race job spec");
  return std::make_unique<RaceContext>(config, assets.File(j["population"].get<std::string>()),
                                       assets.Dir(j["track_dir"].get<std::string>()), env.lut_path,
                                       assets.File(j["model"].get<std::string>()));
}

}  // namespace

jobs::JobSpec RaceJob(const config::RunConfig& config, const std::string& run_id, const std::string& stage,
                      const fs::path& track_dir, const fs::path& population_csv, const fs::path& model_path) {
  std::string track_name;
  jobs::JobSpec job = jobs::TrackPopulationJob(run_id, stage, kKindRace, track_dir, population_csv, &track_name);
  job.assets.push_back(jobs::FileAsset("model/regret_mlp.gtosnn", model_path));
  job.spec = nlohmann::json{{"config", config::ToYaml(config)},
                            {"track_dir", track_name},
                            {"population", "population.csv"},
                            {"model", "model/regret_mlp.gtosnn"}}
                 .dump();
  return job;
}

RaceReplay ReplayRaceStart(const config::RunConfig& config, const fs::path& population_csv, const fs::path& track_dir,
                           const fs::path& lut_path, const fs::path& model_path, int start, int record_every,
                           const StepObserver& gt_observer) {
  const RaceModel model(config, population_csv, track_dir, lut_path, model_path);
  if (start < 0 || start >= static_cast<int>(model.starts.size())) {
    throw Error("--start " + std::to_string(start) + ": the race stage of this config has starts 0.." +
                std::to_string(model.starts.size() - 1) + " (the rows of race/games.csv)");
  }
  objective::OnlineRaceConfig online = model.online;
  online.rollout.record_every = record_every;
  RaceRunner runner(model, online);
  const RaceStart& t = model.starts[static_cast<std::size_t>(start)];
  RaceReplay r;
  r.start = start;
  r.opponent_kind = model.kinds[static_cast<std::size_t>(t.kind)];
  r.ego_id = model.pop.dpp1[static_cast<std::size_t>(t.ego)];
  r.opp_id = model.OpponentId(t);
  r.side = t.side;
  r.line = t.line;
  r.start_s = model.line_s[static_cast<std::size_t>(t.line)];
  r.track_dir = track_dir;
  const RaceOutcome o = runner.Play(static_cast<std::uint32_t>(start), gt_observer);
  r.gt = o.gt;
  r.non_gt = o.non_gt;
  return r;
}

void RegisterRaceTask() {
  jobs::RegisterTaskKind({kKindRace, "worker", MakeContext, [](std::string_view r) { (void)DecodeRaceOutcome(r); }});
}

}  // namespace gtos::tasks
