#include "common/tasks/enumerate_task.h"

#include <algorithm>
#include <cmath>
#include <memory>

#include <nlohmann/json.hpp>

#include "common/config/seeds.h"
#include "common/core/error.h"
#include "common/core/random.h"
#include "common/io/bytes.h"
#include "common/jobs/runtime.h"
#include "common/objective/segment_simulator.h"
#include "common/tasks/register.h"

namespace gtos::tasks {
namespace fs = std::filesystem;

game::ObjectiveGameConfig GameConfigOf(const stages::EnumerateSection& e) {
  game::ObjectiveGameConfig g;
  g.num_segments = e.segments;
  g.num_objectives = 2;
  g.step = e.step;
  g.horizon_s = e.horizon_s;
  g.Validate();
  return g;
}

game::FeatureKind FeatureKindOf(const stages::EnumerateSection& e) {
  return game::ParseFeatureKind(e.features, "enumerate.features");
}

fs::path SpaceFileOf(const fs::path& population_csv) { return population_csv.parent_path() / "objective_space.json"; }

objective::SpaceSpec SpaceSpecOf(const config::RunConfig& config, const fs::path& space_json) {
  std::error_code ec;
  if (!fs::is_regular_file(space_json, ec)) {
    throw Error(space_json.string() + ": not found (the synthesize stage writes it with population.csv; run it first)");
  }
  objective::SpaceSpec s = objective::ReadSpaceSpec(space_json);
  const objective::Units units = objective::ParseUnits(config.objective.units, "objective.units");
  const objective::InverseOver over = objective::ParseInverseOver(config.objective.inverse_over, "objective.inverse_over");
  if (s.units != units || s.inverse_over != over) {
    throw Error(space_json.string() + ": records units " + objective::UnitsName(s.units) + " over " +
                objective::InverseOverName(s.inverse_over) + ", the config asks for " + config.objective.units +
                " over " + config.objective.inverse_over + " (the run directory is of another config)");
  }
  return s;
}

EnumerationModel::EnumerationModel(const config::RunConfig& config, const fs::path& population_csv,
                                   const fs::path& space_json, const fs::path& track_dir, const fs::path& lut_path)
    : g(GameConfigOf(config.Get<stages::EnumerateSection>())),
      pop(objective::ReadPopulation(population_csv)),
      space(&pop, SpaceSpecOf(config, space_json)),
      world(track_dir, lut_path) {
  const stages::EnumerateSection& e = config.Get<stages::EnumerateSection>();
  const RaceLine& line = world.line;
  rollout.lidar_hz = e.lidar_hz;
  // Pairs and their starts (a pure function of the run seed and the pair index).
  const std::uint64_t stage = config::StageSeed(config.run.seed, stages::kEnumerateSeedStream);
  for (int a : pop.dpp1) {
    for (int b : pop.dpp2) {
      const int idx = static_cast<int>(pairs.size());
      Rng rng(DeriveSeed(stage, static_cast<std::uint64_t>(idx)));
      const double s_random = rng.Uniform(0.0, line.line.length());  // drawn either way: same stream
      const double s = e.start == "fixed" ? std::fmod(e.start_s_m, line.line.length()) : s_random;
      const bool ego_ahead = rng.Uniform() < 0.5;
      const double s_ego = ego_ahead ? s + e.gap_m : s, s_opp = ego_ahead ? s : s + e.gap_m;
      TreePair p{a, b, {world.StartOnLine(s_ego, e.start_speed_mps), world.StartOnLine(s_opp, e.start_speed_mps)},
                 rng.NextU64(), {s_ego, s_opp}};
      pairs.push_back(p);
      if (e.max_pairs > 0 && static_cast<int>(pairs.size()) >= e.max_pairs) break;
    }
    if (e.max_pairs > 0 && static_cast<int>(pairs.size()) >= e.max_pairs) break;
  }
}

jobs::JobSpec EnumerateJob(const config::RunConfig& config, const std::string& run_id, const fs::path& track_dir,
                           const fs::path& population_csv) {
  std::string track_name;
  jobs::JobSpec job = jobs::TrackPopulationJob(run_id, "enumerate", kKindEnumerate, track_dir, population_csv, &track_name);
  job.assets.push_back(jobs::FileAsset("objective_space.json", SpaceFileOf(population_csv)));
  job.spec = nlohmann::json{{"config", config::ToYaml(config)},
                            {"track_dir", track_name},
                            {"population", "population.csv"},
                            {"space", "objective_space.json"}}
                 .dump();
  return job;
}

namespace {

constexpr std::uint32_t kSubtreeTag = 0x53425431;  // "SBT1"

void ExpectTag(io::ByteReader& r, std::uint32_t tag, const char* what) {
  if (r.Get<std::uint32_t>() != tag) throw Error(std::string(what) + ": wrong record type or format version");
}

// One thread's share: its own Race (the mutable simulator), never shared.
class EnumerateRunner : public jobs::TaskRunner {
 public:
  explicit EnumerateRunner(const EnumerationModel& m)
      : m_(m), race_(m.world.NewRace()), sim_(&race_, &m.space, m.rollout) {}
  std::string Run(std::string_view payload) override {
    const int t = static_cast<int>(jobs::DecodeTaskIndex(payload));
    if (t >= m_.num_tasks()) {
      throw Error("enumerate task " + std::to_string(t) + " out of range (" + std::to_string(m_.num_tasks()) + " tasks)");
    }
    const int J = m_.g.num_joint_actions();
    const TreePair& p = m_.pairs[static_cast<std::size_t>(t / J)];
    const RaceSnapshot start = race_.Start(p.start, p.seed);
    return EncodeSubtreeResult(game::EnumerateSubtree(sim_, start, m_.V(p.ego), m_.V(p.opp), m_.g, t % J));
  }

 private:
  const EnumerationModel& m_;
  Race race_;
  objective::RaceSegmentSimulator sim_;
};

class EnumerateContext : public jobs::JobContext {
 public:
  EnumerateContext(const config::RunConfig& config, const fs::path& population, const fs::path& space,
                   const fs::path& track_dir, const fs::path& lut)
      : model_(config, population, space, track_dir, lut) {}
  std::unique_ptr<jobs::TaskRunner> NewRunner() const override { return std::make_unique<EnumerateRunner>(model_); }

 private:
  EnumerationModel model_;
};

// The job spec: {"config": canonical YAML, "track_dir": asset folder, "population": asset name}.
std::unique_ptr<jobs::JobContext> MakeContext(const std::string& spec, const jobs::AssetLocator& assets,
                                              const jobs::JobEnvironment& env) {
  const nlohmann::json j = nlohmann::json::parse(spec, nullptr, false);
  for (const char* k : {"config", "track_dir", "population", "space"}) {
    if (j.is_discarded() || !j.is_object() || !j.contains(k) || !j[k].is_string()) {
      throw Error("enumerate job spec: expected {\"config\", \"track_dir\", \"population\", \"space\"} strings");
    }
  }
  const config::RunConfig config = config::ParseConfig(j["config"].get<std::string>(), "enumerate job spec");
  return std::make_unique<EnumerateContext>(config, assets.File(j["population"].get<std::string>()),
                                            assets.File(j["space"].get<std::string>()),
                                            assets.Dir(j["track_dir"].get<std::string>()), env.lut_path);
}

}  // namespace

std::string EncodeSubtreeResult(const game::SubtreeResult& s) {
  io::ByteWriter w;
  w.Put(kSubtreeTag);
  w.Put<std::int32_t>(s.first_joint);
  w.Put<std::int64_t>(s.segments_simulated);
  w.PutVector(s.nodes);
  w.PutVector(s.progress_ego);
  w.PutVector(s.progress_opp);
  std::vector<std::uint8_t> st(s.status.size());
  for (std::size_t i = 0; i < st.size(); ++i) st[i] = static_cast<std::uint8_t>(s.status[i]);
  w.PutVector(st);
  return w.Take();
}

game::SubtreeResult DecodeSubtreeResult(std::string_view bytes) {
  io::ByteReader r(bytes, "SubtreeResult");
  ExpectTag(r, kSubtreeTag, "SubtreeResult");
  game::SubtreeResult s;
  s.first_joint = r.Get<std::int32_t>();
  s.segments_simulated = r.Get<std::int64_t>();
  s.nodes = r.GetVector<std::int64_t>();
  s.progress_ego = r.GetVector<double>();
  s.progress_opp = r.GetVector<double>();
  const std::vector<std::uint8_t> st = r.GetVector<std::uint8_t>();
  r.ExpectEnd();
  const std::size_t n = s.nodes.size();
  if (s.progress_ego.size() != n || s.progress_opp.size() != n || st.size() != n) {
    throw Error("SubtreeResult: record arrays of different lengths");
  }
  s.status.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (st[i] > static_cast<std::uint8_t>(game::SegmentStatus::kCollision)) throw Error("SubtreeResult: bad status");
    s.status[i] = static_cast<game::SegmentStatus>(st[i]);
  }
  return s;
}

GTOS_TASK_KINDS(enumerate) {
  jobs::RegisterTaskKind({kKindEnumerate, "worker", MakeContext,
                          [](std::string_view r) { (void)DecodeSubtreeResult(r); }});
}

}  // namespace gtos::tasks
