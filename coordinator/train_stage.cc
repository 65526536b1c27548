#include "coordinator/train_stage.h"

#include <vector>

#include "common/core/error.h"
#include "common/io/atomic_file.h"
#include "common/io/json_file.h"
#include "common/io/safe_path.h"
#include "common/tasks/train_task.h"

namespace gtos::coord {
namespace fs = std::filesystem;

nlohmann::json RunTrainStage(const config::RunConfig& config, const TrainStageOptions& options) {
  const jobs::JobSpec job = tasks::TrainJob(config, options.run_id, options.run_dir, options.threads);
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

}  // namespace gtos::coord
