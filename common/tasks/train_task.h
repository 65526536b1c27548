// Task kind "train" (role "trainer"): fit the regret MLP on a run's dataset (common/regret) and
// return the model directory as a bundle of files, with the racer bundle
// (common/objective/racer_bundle.h: the model, the population and the Objective Space an online
// racer needs) among them.
//   job spec   {"train": the canonical train: section, "threads": n, "racer": {run_id, the game's
//              shape, features, decisions, population_segment_s, lidar_hz, tau_max_s, units,
//              inverse_over}}; assets dataset/regret_*, population.csv, objective_space.json
//   payload    task index 0  →  result FileBundle (tag "BND1")
// The model file is a deterministic function of the dataset and the train section (its results
// do not depend on the thread count); the sidecar and history also record wall times.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "common/config/run_config.h"
#include "common/jobs/job.h"
#include "common/stages/train.h"

namespace gtos::tasks {

inline constexpr const char* kKindTrain = stages::kTrainKind;

inline constexpr const char* kRacerFile = "racer.gtosracer";  // in model/, next to the regret model

// The train job "<run_id>/train/0": the run directory's dataset/regret_* files, population.csv
// and objective_space.json as assets.
jobs::JobSpec TrainJob(const config::RunConfig& config, const std::string& run_id,
                       const std::filesystem::path& run_dir, int threads);

// A train task's result: (relative path, bytes) of the model directory's files, sidecar last.
// Every name is confined (common/io/safe_path.h): a bundle cannot name a file outside the
// folder it is written into.
using FileBundle = std::vector<std::pair<std::string, std::string>>;
std::string EncodeBundle(const FileBundle& files);
FileBundle DecodeBundle(std::string_view bytes);

}  // namespace gtos::tasks
