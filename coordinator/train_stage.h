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
#include "coordinator/stage.h"

namespace gtos::coord {

// The stage's summary line: the model's held-out argmax agreement against its baselines (-1: not
// in the sidecar).
struct TrainSummary {
  double argmax_agreement = -1, constant_per_action = -1, uniform_random = -1;
  double l1_m = -1;
};

// Returns the model's metrics (its sidecar). Throws gtos::Error when the dataset is missing.
nlohmann::json RunTrainStage(const StageContext& options);
// The summary of those metrics.
TrainSummary TrainSummaryOf(const nlohmann::json& metrics);
// "train: T s; held-out argmax agreement ... ; model in DIR/model".
void PrintTrainSummary(const TrainSummary& s, const StageContext& c, double wall_s);

}  // namespace gtos::coord
