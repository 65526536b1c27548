// Task kind "train" (role "trainer"): fit the regret MLP on a run's dataset (common/regret) and
// return the model directory as a bundle of files.
//   job spec   {"train": the canonical train: section, "threads": n}; assets dataset/regret_*
//   payload    task index 0  →  result FileBundle (tag "BND1")
// The model file is a deterministic function of the dataset and the train section (its results
// do not depend on the thread count); the sidecar and history also record wall times.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "common/config/train_config.h"
#include "common/jobs/job.h"

namespace gtos::tasks {

inline constexpr const char* kKindTrain = "train";

// The train job "<run_id>/train/0": the dataset folder's regret_* files as assets.
jobs::JobSpec TrainJob(const config::TrainConfig& train, const std::string& run_id,
                       const std::filesystem::path& dataset_dir, int threads);

// A train task's result: (relative path, bytes) of the model directory's files, sidecar last.
// Every name is confined (common/io/safe_path.h): a bundle cannot name a file outside the
// folder it is written into.
using FileBundle = std::vector<std::pair<std::string, std::string>>;
std::string EncodeBundle(const FileBundle& files);
FileBundle DecodeBundle(std::string_view bytes);

void RegisterTrainTask();

}  // namespace gtos::tasks
