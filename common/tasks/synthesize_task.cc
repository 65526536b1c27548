#include "common/tasks/synthesize_task.h"

#include <memory>

#include <nlohmann/json.hpp>

#include "common/config/seeds.h"
#include "common/core/error.h"
#include "common/io/bytes.h"
#include "common/jobs/runtime.h"
#include "common/tasks/register.h"

namespace gtos::tasks {
namespace fs = std::filesystem;
using nlohmann::json;

objective::ScenarioOptions ScenarioOptionsOf(const config::RunConfig& config) {
  const stages::SynthesizeSection& s = config.Get<stages::SynthesizeSection>();
  objective::ScenarioOptions o;
  o.count = s.scenarios;
  o.gap_min_m = s.gap_min_m;
  o.gap_max_m = s.gap_max_m;
  o.start_speed_mps = s.start_speed_mps;
  o.stage_seed = config::StageSeed(config.run.seed, stages::kSynthesizeSeedStream);
  return o;
}

SynthesisModel::SynthesisModel(const config::RunConfig& config, const fs::path& track_dir, const fs::path& lut_path)
    : world(track_dir, lut_path) {
  ctx.run_seed = config.run.seed;
  ctx.vehicle = world.vehicle;
  ctx.track = &world.track;
  ctx.line = &world.line;
  ctx.lut = world.lut;
  ctx.rollout.duration = config.Get<stages::SynthesizeSection>().segment_s;
  ctx.rollout.tau_max = config.Get<stages::SynthesizeSection>().tau_max_s;
  ctx.scenarios = objective::MakeScenarios(ScenarioOptionsOf(config), world.line);
}

jobs::JobSpec SynthesizeJob(const config::RunConfig& config, const std::string& run_id, const fs::path& track_dir,
                            int generation) {
  jobs::JobSpec job;
  job.run_id = run_id;
  job.job_id = run_id + "/synthesize/g" + std::to_string(generation);
  job.kind = kKindSynthesize;
  job.assets = jobs::TrackAssets(track_dir);
  const std::string first = job.assets.front().name;
  const json spec = {{"config", config::ToYaml(config)}, {"track_dir", first.substr(0, first.rfind('/'))}};
  job.spec = spec.dump();
  return job;
}

namespace {

constexpr std::uint32_t kEvalTaskTag = 0x45544B31;    // "ETK1"
constexpr std::uint32_t kEvalResultTag = 0x45525331;  // "ERS1"

void ExpectTag(io::ByteReader& r, std::uint32_t tag, const char* what) {
  if (r.Get<std::uint32_t>() != tag) throw Error(std::string(what) + ": wrong record type or format version");
}

class SynthesizeRunner : public jobs::TaskRunner {
 public:
  explicit SynthesizeRunner(const objective::EvalContext& ctx) : ev_(ctx) {}
  std::string Run(std::string_view payload) override { return EncodeEvalResult(ev_.Evaluate(DecodeEvalTask(payload))); }

 private:
  objective::Evaluator ev_;
};

class SynthesizeContext : public jobs::JobContext {
 public:
  SynthesizeContext(const config::RunConfig& config, const fs::path& track_dir, const fs::path& lut)
      : model_(config, track_dir, lut) {}
  std::unique_ptr<jobs::TaskRunner> NewRunner() const override {
    return std::make_unique<SynthesizeRunner>(model_.ctx);
  }

 private:
  SynthesisModel model_;
};

// The job spec: {"config": canonical YAML, "track_dir": asset folder of the track}.
std::unique_ptr<jobs::JobContext> MakeContext(const std::string& spec, const jobs::AssetLocator& assets,
                                              const jobs::JobEnvironment& env) {
  const json j = json::parse(spec, nullptr, false);
  if (j.is_discarded() || !j.is_object() || !j.contains("config") || !j.contains("track_dir") ||
      !j["config"].is_string() || !j["track_dir"].is_string()) {
    throw Error("synthesize job spec: expected {\"config\": yaml, \"track_dir\": name}");
  }
  const config::RunConfig config = config::ParseConfig(j["config"].get<std::string>(), "synthesize job spec");
  return std::make_unique<SynthesizeContext>(config, assets.Dir(j["track_dir"].get<std::string>()), env.lut_path);
}

}  // namespace

std::string EncodeEvalTask(const objective::EvalTask& t) {
  io::ByteWriter w;
  w.Put(kEvalTaskTag);
  w.Put<std::uint64_t>(t.run_seed);
  w.Put<std::int32_t>(t.generation);
  w.Put<std::int32_t>(t.genome);
  for (double x : t.theta.theta) w.Put<double>(x);
  std::vector<std::int32_t> sc(t.scenarios.begin(), t.scenarios.end());
  w.PutVector(sc);
  return w.Take();
}

objective::EvalTask DecodeEvalTask(std::string_view bytes) {
  io::ByteReader r(bytes, "EvalTask");
  ExpectTag(r, kEvalTaskTag, "EvalTask");
  objective::EvalTask t;
  t.run_seed = r.Get<std::uint64_t>();
  t.generation = r.Get<std::int32_t>();
  t.genome = r.Get<std::int32_t>();
  for (double& x : t.theta.theta) x = r.Get<double>();
  const std::vector<std::int32_t> sc = r.GetVector<std::int32_t>();
  t.scenarios.assign(sc.begin(), sc.end());
  r.ExpectEnd();
  return t;
}

std::string EncodeEvalResult(const objective::EvalResult& res) {
  io::ByteWriter w;
  w.Put(kEvalResultTag);
  w.Put<std::int32_t>(res.generation);
  w.Put<std::int32_t>(res.genome);
  w.Put<std::uint64_t>(res.outcomes.size());
  for (const objective::ScenarioOutcome& o : res.outcomes) {
    w.Put<double>(o.f_agg);
    w.Put<double>(o.f_res);
    w.Put<std::uint8_t>(static_cast<std::uint8_t>((o.crash ? 1 : 0) | (o.crash_opponent ? 2 : 0) | (o.overtake ? 4 : 0)));
  }
  return w.Take();
}

objective::EvalResult DecodeEvalResult(std::string_view bytes) {
  io::ByteReader r(bytes, "EvalResult");
  ExpectTag(r, kEvalResultTag, "EvalResult");
  objective::EvalResult res;
  res.generation = r.Get<std::int32_t>();
  res.genome = r.Get<std::int32_t>();
  const std::uint64_t n = r.Get<std::uint64_t>();
  if (n > bytes.size()) throw Error("EvalResult: implausible outcome count " + std::to_string(n));
  res.outcomes.resize(n);
  for (objective::ScenarioOutcome& o : res.outcomes) {
    o.f_agg = r.Get<double>();
    o.f_res = r.Get<double>();
    const auto flags = r.Get<std::uint8_t>();
    if (flags > 7) throw Error("EvalResult: bad outcome flags");
    o.crash = (flags & 1) != 0;
    o.crash_opponent = (flags & 2) != 0;
    o.overtake = (flags & 4) != 0;
  }
  r.ExpectEnd();
  return res;
}

GTOS_TASK_KINDS(synthesize) {
  jobs::RegisterTaskKind({kKindSynthesize, "worker", MakeContext,
                          [](std::string_view r) { (void)DecodeEvalResult(r); }});
}

}  // namespace gtos::tasks
