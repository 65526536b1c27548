#include "coordinator/train_stage.h"

#include <cstdio>
#include <vector>

#include "common/core/error.h"
#include "common/io/atomic_file.h"
#include "common/io/json_file.h"
#include "common/io/safe_path.h"
#include "common/tasks/train_task.h"

namespace gtos::coord {
namespace fs = std::filesystem;

nlohmann::json RunTrainStage(const StageContext& options) {
  const config::RunConfig& config = *options.config;
  const jobs::JobSpec job = tasks::TrainJob(config, options.run_id, options.run_dir, options.train_threads);
  jobs::LocalJobExecutor local(1, jobs::JobEnvironment{{}, options.progress});
  jobs::JobExecutor* executor = options.jobs != nullptr ? options.jobs : &local;
  const std::vector<std::string> out = executor->Run(job, {jobs::EncodeTaskIndex(0)}, {});
  const tasks::FileBundle files = tasks::DecodeBundle(out.at(0));
  nlohmann::json metrics;
  for (const auto& [name, bytes] : files) {
    const fs::path target = io::ConfinedPath(options.run_dir, name, "model bundle");
    fs::create_directories(target.parent_path());
    io::WriteFileAtomic(target, bytes);
    if (name == "model/regret_mlp.json") metrics = io::ParseJsonStrict(bytes, target.string());  // depth-limited
  }
  return metrics;
}

TrainSummary TrainSummaryOf(const nlohmann::json& m) {
  const nlohmann::json v = m.value("validation", nlohmann::json::object());
  const nlohmann::json b = m.value("baselines", nlohmann::json::object());
  auto agreement = [](const nlohmann::json& j) { return j.value("argmax_agreement", -1.0); };
  TrainSummary s;
  s.argmax_agreement = agreement(v);
  s.constant_per_action = agreement(b.value("constant_per_action", nlohmann::json::object()));
  s.uniform_random = agreement(b.value("uniform_random", nlohmann::json::object()));
  s.l1_m = v.value("l1_m", -1.0);
  return s;
}

void PrintTrainSummary(const TrainSummary& s, const StageContext& c, double wall_s) {
  std::fprintf(stderr,
               "train: %.1f s; held-out argmax agreement %.3f (constant per action %.3f, random %.3f), L1 %.4f "
               "m; model in %s/model\n",
               wall_s, s.argmax_agreement, s.constant_per_action, s.uniform_random, s.l1_m, c.run_dir.c_str());
}

GTOS_STAGE_RUN(train) {
  return StageRunOf<TrainSummary>([](const StageContext& c) { return TrainSummaryOf(RunTrainStage(c)); },
                                  PrintTrainSummary);
}

}  // namespace gtos::coord
