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
#include "common/sim/collision.h"
#include "common/tasks/enumerate_task.h"
#include "common/tasks/register.h"

namespace gtos::tasks {
namespace fs = std::filesystem;

namespace {

std::uint64_t RaceStream(std::uint64_t run_seed) { return config::StageSeed(run_seed, stages::kRaceSeedStream); }

constexpr double kStartClearance = 0.1;  // m: both start footprints grown by this must be clear of walls
constexpr int kMaxLineDraws = 200;

bool StartClear(const TrackModel& track, const CarStart& c, const VehicleParams& v) {
  OrientedBox box;
  box.x = c.x;
  box.y = c.y;
  box.yaw = c.yaw;
  box.length = v.length + 2 * kStartClearance;
  box.width = v.width + 2 * kStartClearance;
  return !BoxHitsMap(track.map(), box);
}

}  // namespace

std::string ModelLayoutHash(const config::RunConfig& config) {
  return nn::FeatureLayoutHash(game::FeatureLayout(GameConfigOf(config.Get<stages::EnumerateSection>()), FeatureKindOf(config.Get<stages::EnumerateSection>())).Names());
}

RaceModel::RaceModel(const config::RunConfig& cfg, const fs::path& population_csv, const fs::path& space_json,
                     const fs::path& track_dir, const fs::path& lut_path, const fs::path& model_path)
    : config(cfg),
      g(GameConfigOf(cfg.Get<stages::EnumerateSection>())),
      kinds(stages::RaceOpponentKinds(cfg.Get<stages::RaceSection>())),
      pop(objective::ReadPopulation(population_csv)),
      space(&pop, SpaceSpecOf(cfg, space_json)),
      world(track_dir, lut_path),
      unseen_line(DriveLine(world.track, world.vehicle, SoloLapsOptions{}.profile, SoloLapsOptions{}.min_clearance)),
      model(nn::LoadModel(model_path, ModelLayoutHash(cfg))) {
  const stages::RaceSection& r = cfg.Get<stages::RaceSection>();
  online.game = g;
  online.features = FeatureKindOf(cfg.Get<stages::EnumerateSection>());
  online.decisions = stages::RaceDecisions(cfg);
  online.population_segment_s = cfg.Get<stages::SynthesizeSection>().segment_s;
  online.rollout.lidar_hz = cfg.Get<stages::EnumerateSection>().lidar_hz;
  online.rollout.tau_max = cfg.Get<stages::SynthesizeSection>().tau_max_s;
  // Fresh agents for the experiment when the run drew them (population.csv's P_DPP3, P_DPP4).
  const bool fresh = !pop.dpp3.empty() && !pop.dpp4.empty();
  egos = fresh ? pop.dpp3 : pop.dpp1;
  non_gt = fresh ? pop.dpp4 : pop.dpp2;
  const std::uint64_t stage = RaceStream(cfg.run.seed);
  const bool side_by_side = r.start == "side_by_side";
  const double length = world.line.line.length();
  for (int l = 0; l < r.lines; ++l) {
    Rng rng(DeriveSeed(stage, static_cast<std::uint64_t>(l)));
    double s = rng.Uniform(0.0, length);
    if (side_by_side) {
      int draws = 1;
      const auto clear = [&](double at) {
        return StartClear(world.track, Race::OnLine(world.line, at, r.lateral_m, 0.0), world.vehicle) &&
               StartClear(world.track, Race::OnLine(world.line, at, -r.lateral_m, 0.0), world.vehicle);
      };
      while (!clear(s)) {
        if (++draws > kMaxLineDraws) {
          throw Error("race: no start line of " + world.track.name() + " has room for two cars side by side at ±" +
                      std::to_string(r.lateral_m) + " m of the planner line (lower race.lateral_m or use "
                      "race.start: staggered)");
        }
        s = rng.Uniform(0.0, length);
      }
    }
    line_s.push_back(s);
  }
  const int n_opp = static_cast<int>(non_gt.size());
  for (int j = 0; j < n_opp; ++j) {  // the random opponents: one θ of P_all per variant
    Rng rng(DeriveSeed(stage, 0x4A4D0000ULL + static_cast<std::uint64_t>(j)));
    random_opp.push_back(static_cast<int>(rng.Uniform(0.0, 1.0) * pop.archive.size()) % pop.archive.size());
  }
  // The unseen opponents, speed scales evenly over [0.8, 1.0] (one per opponent variant): the
  // Frenet planner on its own line, or pure pursuit with the vehicle-model steering of the line
  // the pure-pursuit demo drives (the race line moved 0.45 m from walls where the corridor
  // allows; the planner line passes 0.16 m from wall cells in places).
  const auto speed = [&](int j) { return n_opp > 1 ? 0.8 + 0.2 * j / (n_opp - 1) : 0.9; };
  if (r.unseen == "frenet") {
    const RaceLine frenet_line = FrenetLine(world.track, world.vehicle);
    frenet.reserve(static_cast<std::size_t>(n_opp));
    for (int j = 0; j < n_opp; ++j) {
      FrenetConfig fc;
      fc.speed_scale = speed(j);
      frenet.emplace_back(world.track, frenet_line, world.vehicle, fc);
    }
  } else {
    PurePursuitConfig pp;
    pp.model = true;
    pp.vehicle = world.vehicle;
    pp.delay = world.vehicle.steer_delay_steps * WorldOptions{}.dt;
    pursuit.reserve(static_cast<std::size_t>(n_opp));
    for (int j = 0; j < n_opp; ++j) {
      pp.speed_scale = speed(j);
      pursuit.emplace_back(unseen_line, pp);
    }
  }
  int pairings = 0;
  for (int k = 0; k < static_cast<int>(kinds.size()); ++k) {
    for (int i = 0; i < static_cast<int>(egos.size()); ++i) {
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
  return Kind(t) == "non_gt" ? non_gt[static_cast<std::size_t>(t.opp)] : random_opp[static_cast<std::size_t>(t.opp)];
}

objective::OpponentSpec RaceModel::Opponent(const RaceStart& t) const {
  objective::OpponentSpec o;
  if (Kind(t) == "unseen") {
    if (!frenet.empty()) o.frenet = &frenet[static_cast<std::size_t>(t.opp)];
    if (!pursuit.empty()) o.pursuit = &pursuit[static_cast<std::size_t>(t.opp)];
  } else {
    o.theta = objective::ThetaOf(pop.archive[OpponentId(t)]);
  }
  return o;
}

void RaceModel::Starts(const RaceStart& t, CarStart out[2]) const {
  const stages::RaceSection& r = config.Get<stages::RaceSection>();
  const double s = line_s[static_cast<std::size_t>(t.line)];
  const double v_cap = config.Get<stages::EnumerateSection>().start_speed_mps;
  if (r.start == "side_by_side") {
    const double d = t.side == 0 ? r.lateral_m : -r.lateral_m;  // side 0: the ego on the left
    const double v = std::min(v_cap, world.line.SpeedAt(s));
    out[0] = Race::OnLine(world.line, s, d, v);
    out[1] = Race::OnLine(world.line, s, -d, v);
    return;
  }
  const double gap = config.Get<stages::EnumerateSection>().gap_m;
  const double s_ego = t.side == 1 ? s + gap : s, s_opp = t.side == 1 ? s : s + gap;
  out[0] = world.StartOnLine(s_ego, v_cap);
  out[1] = world.StartOnLine(s_opp, v_cap);
}

// ---- the result codec ----

namespace {

constexpr std::uint32_t kRaceTag = 0x52434533;  // "RCE3"

void PutPoints(io::ByteWriter& w, const std::vector<game::ObjectivePoint>& p) {
  std::vector<double> v;
  for (const auto& x : p) v.insert(v.end(), {x.v[0], x.v[1]});
  w.PutVector(v);
}

std::vector<game::ObjectivePoint> GetPoints(io::ByteReader& rd) {
  const std::vector<double> v = rd.GetVector<double>();
  if (v.size() % 2 != 0) throw Error("race result: odd number of V coordinates");
  std::vector<game::ObjectivePoint> out;
  for (std::size_t i = 0; i < v.size(); i += 2) out.push_back({{v[i], v[i + 1], 0, 0}});
  return out;
}

void PutRace(io::ByteWriter& w, const objective::OnlineRaceResult& r) {
  w.Put<double>(r.gap_m);
  w.Put<std::uint8_t>(r.collision ? 1 : 0);
  w.Put<std::int32_t>(r.segments_played);
  w.PutVector(r.segment_gap);
  std::vector<std::int32_t> actions(r.ego.actions.begin(), r.ego.actions.end());
  w.PutVector(actions);
  std::vector<std::int32_t> ids(r.ego.inverse_ids.begin(), r.ego.inverse_ids.end());
  w.PutVector(ids);
  PutPoints(w, r.ego.v);
  PutPoints(w, r.ego.opp_located);
}

objective::OnlineRaceResult GetRace(io::ByteReader& rd) {
  objective::OnlineRaceResult r;
  r.gap_m = rd.Get<double>();
  const auto c = rd.Get<std::uint8_t>();
  if (c > 1) throw Error("race result: collision flag " + std::to_string(c));
  r.collision = c == 1;
  r.segments_played = rd.Get<std::int32_t>();
  r.segment_gap = rd.GetVector<double>();
  for (int a : rd.GetVector<std::int32_t>()) r.ego.actions.push_back(a);
  for (int id : rd.GetVector<std::int32_t>()) r.ego.inverse_ids.push_back(id);
  r.ego.v = GetPoints(rd);
  r.ego.opp_located = GetPoints(rd);
  const auto n = static_cast<std::size_t>(r.segments_played);
  if (r.segments_played < 0 || r.segment_gap.size() != n || r.ego.inverse_ids.size() != n || r.ego.v.size() != n ||
      r.ego.opp_located.size() != n || r.ego.actions.size() > n) {
    throw Error("race result: histories of different lengths");
  }
  return r;
}

}  // namespace

std::string EncodeRaceOutcome(const RaceOutcome& o) {
  io::ByteWriter w;
  w.Put(kRaceTag);
  PutRace(w, o.gt);
  PutRace(w, o.non_gt);
  w.Put<std::uint8_t>(o.has_control ? 1 : 0);
  if (o.has_control) PutRace(w, o.control);
  return w.Take();
}

RaceOutcome DecodeRaceOutcome(std::string_view bytes) {
  io::ByteReader rd(bytes, "race.h2h result");
  if (rd.Get<std::uint32_t>() != kRaceTag) throw Error("race.h2h result: wrong record type or format version");
  RaceOutcome o;
  o.gt = GetRace(rd);
  o.non_gt = GetRace(rd);
  const auto c = rd.Get<std::uint8_t>();
  if (c > 1) throw Error("race.h2h result: control flag " + std::to_string(c));
  o.has_control = c == 1;
  if (o.has_control) o.control = GetRace(rd);
  rd.ExpectEnd();
  return o;
}

// ---- the worker side ----

namespace {

// Both races of start t: the GT ego's (with `observer`) and the non-GT ego's, from one snapshot.
RaceOutcome PlayStart(const RaceModel& m, Race* race, objective::OnlineRacer* gt, objective::OnlineRacer* non_gt,
                      objective::OnlineRacer* control, std::uint32_t t, const StepObserver& observer = {}) {
  if (t >= m.starts.size()) {
    throw Error("race start " + std::to_string(t) + " out of range (" + std::to_string(m.starts.size()) + " starts)");
  }
  const RaceStart& task = m.starts[t];
  CarStart starts[2];
  m.Starts(task, starts);
  const RaceSnapshot start = race->Start(starts, DeriveSeed(RaceStream(m.config.run.seed), 0x52430000ULL + t));
  const game::ObjectivePoint v0 = m.space.V(m.EgoId(task));
  const objective::OpponentSpec opp = m.Opponent(task);
  RaceOutcome o;
  o.gt = gt->Run(start, v0, opp, observer);
  o.non_gt = non_gt->Run(start, v0, opp, {});
  if (control != nullptr) {
    o.has_control = true;
    o.control = control->Run(start, v0, opp, {});
  }
  return o;
}

// One thread's share: its own Race (the mutable simulator) and predictor.
class RaceRunner : public jobs::TaskRunner {
 public:
  RaceRunner(const RaceModel& m, const objective::OnlineRaceConfig& online)
      : m_(m),
        race_(m.world.NewRace()),
        predictor_(m.model, m.g.num_actions()),
        gt_(&race_, objective::GtPolicy{&m.space, &predictor_}, online),
        non_gt_(&race_, objective::GtPolicy{&m.space, nullptr}, online),
        control_(&race_, objective::GtPolicy{&m.space, nullptr, std::max(0, m.config.Get<stages::RaceSection>().control_action)}, online) {}
  explicit RaceRunner(const RaceModel& m) : RaceRunner(m, m.online) {}

  std::string Run(std::string_view payload) override {
    return EncodeRaceOutcome(PlayStart(m_, &race_, &gt_, &non_gt_, Control(), jobs::DecodeTaskIndex(payload)));
  }
  RaceOutcome Play(std::uint32_t t, const StepObserver& observer) {
    return PlayStart(m_, &race_, &gt_, &non_gt_, Control(), t, observer);
  }

 private:
  const RaceModel& m_;
  Race race_;
  objective::OnlineRacer* Control() { return m_.config.Get<stages::RaceSection>().control_action >= 0 ? &control_ : nullptr; }

  nn::Predictor predictor_;
  objective::OnlineRacer gt_, non_gt_, control_;
};

class RaceContext : public jobs::JobContext {
 public:
  RaceContext(const config::RunConfig& config, const fs::path& population, const fs::path& space,
              const fs::path& track_dir, const fs::path& lut, const fs::path& model)
      : model_(config, population, space, track_dir, lut, model) {}
  std::unique_ptr<jobs::TaskRunner> NewRunner() const override { return std::make_unique<RaceRunner>(model_); }

 private:
  RaceModel model_;
};

std::unique_ptr<jobs::JobContext> MakeContext(const std::string& spec, const jobs::AssetLocator& assets,
                                              const jobs::JobEnvironment& env) {
  const nlohmann::json j = nlohmann::json::parse(spec, nullptr, false);
  for (const char* k : {"config", "track_dir", "population", "space", "model"}) {
    if (j.is_discarded() || !j.is_object() || !j.contains(k) || !j[k].is_string()) {
      throw Error("race job spec: expected {\"config\", \"track_dir\", \"population\", \"space\", \"model\"} strings");
    }
  }
  const config::RunConfig config = config::ParseConfig(j["config"].get<std::string>(), "race job spec");
  return std::make_unique<RaceContext>(config, assets.File(j["population"].get<std::string>()),
                                       assets.File(j["space"].get<std::string>()),
                                       assets.Dir(j["track_dir"].get<std::string>()), env.lut_path,
                                       assets.File(j["model"].get<std::string>()));
}

}  // namespace

jobs::JobSpec RaceJob(const config::RunConfig& config, const std::string& run_id, const std::string& stage,
                      const fs::path& track_dir, const fs::path& population_csv, const fs::path& model_path) {
  std::string track_name;
  jobs::JobSpec job = jobs::TrackPopulationJob(run_id, stage, kKindRace, track_dir, population_csv, &track_name);
  job.assets.push_back(jobs::FileAsset("objective_space.json", SpaceFileOf(population_csv)));
  job.assets.push_back(jobs::FileAsset("model/regret_mlp.gtosnn", model_path));
  job.spec = nlohmann::json{{"config", config::ToYaml(config)},
                            {"track_dir", track_name},
                            {"population", "population.csv"},
                            {"space", "objective_space.json"},
                            {"model", "model/regret_mlp.gtosnn"}}
                 .dump();
  return job;
}

RaceReplay ReplayRaceStart(const config::RunConfig& config, const fs::path& population_csv, const fs::path& track_dir,
                           const fs::path& lut_path, const fs::path& model_path, int start, int record_every,
                           const StepObserver& gt_observer) {
  const RaceModel model(config, population_csv, SpaceFileOf(population_csv), track_dir, lut_path, model_path);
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
  r.opponent_kind = model.Kind(t);
  r.ego_id = model.EgoId(t);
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

GTOS_TASK_KINDS(race) {
  jobs::RegisterTaskKind({kKindRace, "worker", MakeContext, [](std::string_view r) { (void)DecodeRaceOutcome(r); }});
}

}  // namespace gtos::tasks
