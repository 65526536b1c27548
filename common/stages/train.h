// The train stage's common part (the regret model, issues 7 and 8): its config section is the
// train: section (common/config/train_config.h: the trainer also reads it alone), written after
// every other section; it draws from train.seed, not from a stage stream. The stage: one task of
// kind train (common/tasks/train_task.h, taken by a trainer) fits the regret MLP on the run's
// dataset (docs/stages.md#train); its Run is coordinator/train_stage.cc. Its report section: the
// model's held-out figures against its baselines.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

namespace gtos::stages {

inline constexpr const char* kTrainKind = "train";

// The regret model's section of report.md (held-out agreement and regret given up against the
// per-action constant and uniform random; how training ended); "" when the run has none. `run`:
// a run object of report.json.
std::string ModelMarkdown(const nlohmann::json& run);

}  // namespace gtos::stages
