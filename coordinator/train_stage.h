// The train stage (issues 7 and 8): one task of kind "train" that fits the regret MLP on the
// run's dataset (common/tasks/train_task.h) and returns the model directory as a bundle of files. Locally
// it runs in this process; with the DDS executor it goes to a gtos-trainer --watch process
// (role "trainer"), which gets the dataset over the bus and also publishes the model on
// gtos_model. The coordinator writes the bundle into the run directory:
//   model/regret_mlp.gtosnn, model/regret_mlp.json, model/train_config.yaml, model/history.csv,
//   figures/training_curve.png
// The model file is a deterministic function of the dataset and the train section (the
// trainer's results do not depend on its thread count); the sidecar and history also record
// wall times, which do not repeat.
#pragma once

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "common/config/run_config.h"
#include "common/jobs/runtime.h"

namespace gtos::coord {

struct TrainStageOptions {
  std::filesystem::path run_dir;
  jobs::JobExecutor* jobs = nullptr;  // not owned; null: in this process
  std::string run_id = "local";
  int threads = 2;                    // threads of the training (its results do not depend on them)
  bool progress = true;
};

// Returns the model's metrics (its sidecar). Throws gtos::Error when the dataset is missing.
nlohmann::json RunTrainStage(const config::RunConfig& config, const TrainStageOptions& options);

}  // namespace gtos::coord
