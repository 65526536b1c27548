#include "common/tasks/train_task.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <fstream>
#include <memory>
#include <sstream>

#include <nlohmann/json.hpp>

#include "common/core/error.h"
#include "common/core/file.h"
#include "common/io/atomic_file.h"
#include "common/io/bytes.h"
#include "common/io/safe_path.h"
#include "common/game/features.h"
#include "common/jobs/runtime.h"
#include "common/objective/racer_bundle.h"
#include "common/regret/fit.h"
#include "common/stages/enumerate.h"
#include "common/stages/race.h"
#include "common/stages/synthesize.h"
#include "common/tasks/register.h"

namespace gtos::tasks {
namespace fs = std::filesystem;
namespace {

constexpr std::uint32_t kBundleTag = 0x424E4431;  // "BND1"

std::string ReadAll(const fs::path& p) { return ReadRegularFile(p, "train output"); }

// The files a train task returns, in write order (the sidecar last: a model directory is
// complete exactly when its sidecar exists); the racer bundle goes in before the sidecar.
const char* const kBundleFiles[] = {"model/train_config.yaml", "model/history.csv", "figures/training_curve.png",
                                    "model/regret_mlp.gtosnn"};
constexpr const char* kSidecarFile = "model/regret_mlp.json";

// What the racer bundle needs besides the model: the population, its space and the race shape.
struct RacerInputs {
  objective::RacerBundle base;  // everything but the model file
};

RacerInputs ReadRacerInputs(const nlohmann::json& r, const fs::path& population, const fs::path& space) {
  RacerInputs in;
  objective::RacerBundle& b = in.base;
  b.run_id = r.at("run_id").get<std::string>();
  b.race.game.num_segments = r.at("num_segments").get<int>();
  b.race.game.num_objectives = r.at("num_objectives").get<int>();
  b.race.game.step = r.at("step").get<double>();
  b.race.game.horizon_s = r.at("horizon_s").get<double>();
  b.race.game.Validate();
  b.race.features = game::ParseFeatureKind(r.at("features").get<std::string>(), "train job spec");
  b.race.decisions = r.at("decisions").get<int>();
  b.race.population_segment_s = r.at("population_segment_s").get<double>();
  b.race.rollout.lidar_hz = r.at("lidar_hz").get<double>();
  b.race.rollout.tau_max = r.at("tau_max_s").get<double>();
  b.population = objective::ReadPopulation(population);
  b.space = objective::ReadSpaceSpec(space);
  if (objective::UnitsName(b.space.units) != r.at("units").get<std::string>() ||
      objective::InverseOverName(b.space.inverse_over) != r.at("inverse_over").get<std::string>()) {
    throw Error(space.string() + ": records other units or another inverse set than the run config");
  }
  return in;
}

class TrainRunner : public jobs::TaskRunner {
 public:
  TrainRunner(fs::path dataset, std::string train_yaml, int threads, bool progress, const RacerInputs* racer)
      : dataset_(std::move(dataset)), yaml_(std::move(train_yaml)), threads_(threads), progress_(progress), racer_(racer) {}
  std::string Run(std::string_view payload) override {
    if (jobs::DecodeTaskIndex(payload) != 0) throw Error("a train job has one task (0)");
    static std::atomic<int> counter{0};
    const fs::path tmp = fs::temp_directory_path() /
                         ("gtos-train-" + std::to_string(getpid()) + "-" + std::to_string(counter++));
    fs::remove_all(tmp);
    fs::create_directories(tmp);
    struct Cleanup {
      fs::path p;
      ~Cleanup() {
        std::error_code ec;
        fs::remove_all(p, ec);
      }
    } cleanup{tmp};
    io::WriteFileAtomic(tmp / "train.yaml", yaml_);
    regret::FitOptions o;
    o.dataset = dataset_;
    o.out = tmp / "out";
    o.config = tmp / "train.yaml";
    o.threads = threads_;
    o.progress = progress_;
    regret::FitRegretModel(o);
    FileBundle files;
    for (const char* f : kBundleFiles) files.emplace_back(f, ReadAll(o.out / f));
    objective::RacerBundle racer = racer_->base;
    racer.model_file = files.back().second;  // model/regret_mlp.gtosnn
    files.emplace_back(std::string("model/") + kRacerFile, objective::EncodeRacerBundle(racer));
    files.emplace_back(kSidecarFile, ReadAll(o.out / kSidecarFile));
    return EncodeBundle(files);
  }

 private:
  fs::path dataset_;
  std::string yaml_;
  int threads_;
  bool progress_;
  const RacerInputs* racer_;
};

class TrainContext : public jobs::JobContext {
 public:
  TrainContext(fs::path dataset, std::string yaml, int threads, bool progress, RacerInputs racer)
      : dataset_(std::move(dataset)), yaml_(std::move(yaml)), threads_(threads), progress_(progress),
        racer_(std::move(racer)) {}
  std::unique_ptr<jobs::TaskRunner> NewRunner() const override {
    return std::make_unique<TrainRunner>(dataset_, yaml_, threads_, progress_, &racer_);
  }

 private:
  fs::path dataset_;
  std::string yaml_;
  int threads_;
  bool progress_;
  RacerInputs racer_;
};

}  // namespace

std::string EncodeBundle(const FileBundle& files) {
  io::ByteWriter w;
  w.Put(kBundleTag);
  w.Put<std::uint64_t>(files.size());
  for (const auto& [name, bytes] : files) {
    w.PutString(name);
    w.PutString(bytes);
  }
  return w.Take();
}

FileBundle DecodeBundle(std::string_view bytes) {
  io::ByteReader r(bytes, "model bundle");
  if (r.Get<std::uint32_t>() != kBundleTag) throw Error("model bundle: wrong record type or format version");
  const std::uint64_t n = r.Get<std::uint64_t>();
  if (n > 64) throw Error("model bundle: implausible file count " + std::to_string(n));
  FileBundle files;
  for (std::uint64_t i = 0; i < n; ++i) {
    std::string name = r.GetString();
    const std::string why = io::WhyNotConfined(name);
    if (!why.empty()) throw Error("model bundle: file name '" + io::PrintableName(name) + "' " + why);
    files.emplace_back(std::move(name), r.GetString());
  }
  r.ExpectEnd();
  return files;
}

namespace {

std::unique_ptr<jobs::JobContext> MakeContext(const std::string& spec, const jobs::AssetLocator& assets,
                                              const jobs::JobEnvironment& env) {
  const nlohmann::json j = nlohmann::json::parse(spec, nullptr, false);
  if (j.is_discarded() || !j.is_object() || !j.contains("train") || !j["train"].is_string() || !j.contains("threads") ||
      !j["threads"].is_number_integer() || j["threads"].get<long long>() < 1 || j["threads"].get<long long>() > 64 ||
      !j.contains("racer") || !j["racer"].is_object()) {
    throw Error("train job spec: expected {\"train\": yaml, \"threads\": 1..64, \"racer\": {...}}");
  }
  (void)config::ParseTrainConfig(j["train"].get<std::string>(), "train job spec");  // fail early
  RacerInputs racer;
  try {
    racer = ReadRacerInputs(j["racer"], assets.File("population.csv"), assets.File("objective_space.json"));
  } catch (const nlohmann::json::exception& e) {
    throw Error(std::string("train job spec: the racer section has a missing or mistyped field (") + e.what() + ")");
  }
  return std::make_unique<TrainContext>(assets.Dir("dataset"), j["train"].get<std::string>(), j["threads"].get<int>(),
                                        env.progress, std::move(racer));
}

// What the trainer publishes from a train result: the regret model under its --model-name, and
// the racer bundle (model + population + Objective Space: what `gtos race --pull racer` races)
// under "racer", both with the model's sidecar.
std::vector<jobs::PublishedModel> PublishedModels(std::string_view result) {
  std::string blob, sidecar, racer;
  for (const auto& [file, bytes] : DecodeBundle(result)) {
    if (file == std::string("model/") + regret::kModelFile) blob = bytes;
    if (file == std::string("model/") + regret::kModelSidecar) sidecar = bytes;
    if (file == std::string("model/") + kRacerFile) racer = bytes;
  }
  if (blob.empty()) throw Error("holds no model file");
  std::vector<jobs::PublishedModel> out = {{"", blob, sidecar}};
  if (!racer.empty()) out.push_back({"racer", racer, sidecar});
  return out;
}

}  // namespace

jobs::JobSpec TrainJob(const config::RunConfig& config, const std::string& run_id, const fs::path& run_dir,
                       int threads) {
  const fs::path dataset_dir = run_dir / "dataset";
  std::error_code ec;
  if (!fs::is_regular_file(dataset_dir / "regret_dataset.json", ec)) {
    throw Error((dataset_dir / "regret_dataset.json").string() + ": not found (run the enumerate stage first)");
  }
  jobs::JobSpec job;
  job.run_id = run_id;
  job.job_id = run_id + "/train/0";
  job.kind = kKindTrain;
  for (const auto& e : fs::directory_iterator(dataset_dir)) {
    const std::string name = e.path().filename().string();
    if (e.is_regular_file() && name.rfind("regret_", 0) == 0) job.assets.push_back(jobs::FileAsset("dataset/" + name, e.path()));
  }
  std::sort(job.assets.begin(), job.assets.end(),
            [](const jobs::AssetFile& a, const jobs::AssetFile& b) { return a.name < b.name; });
  job.assets.push_back(jobs::FileAsset("population.csv", run_dir / "population.csv"));
  job.assets.push_back(jobs::FileAsset("objective_space.json", run_dir / "objective_space.json"));
  const nlohmann::json racer = {{"run_id", run_id},
                                {"num_segments", config.Get<stages::EnumerateSection>().segments},
                                {"num_objectives", 2},
                                {"step", config.Get<stages::EnumerateSection>().step},
                                {"horizon_s", config.Get<stages::EnumerateSection>().horizon_s},
                                {"features", config.Get<stages::EnumerateSection>().features},
                                {"decisions", stages::RaceDecisions(config)},
                                {"population_segment_s", config.Get<stages::SynthesizeSection>().segment_s},
                                {"lidar_hz", config.Get<stages::EnumerateSection>().lidar_hz},
                                {"tau_max_s", config.Get<stages::SynthesizeSection>().tau_max_s},
                                {"units", config.objective.units},
                                {"inverse_over", config.objective.inverse_over}};
  job.spec = nlohmann::json{{"train", config::ToYaml(config.Get<config::TrainConfig>())}, {"threads", threads}, {"racer", racer}}.dump();
  return job;
}

GTOS_TASK_KINDS(train) {
  jobs::RegisterTaskKind({kKindTrain, "trainer", MakeContext, [](std::string_view r) { (void)DecodeBundle(r); },
                          PublishedModels});
}

}  // namespace gtos::tasks
