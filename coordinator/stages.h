// The stage table: every stage the coordinator can run, in the default order, with the function
// that plans it, runs its jobs on the executor, writes its outputs and prints its summary line.
// A new stage is one task kind (common/tasks/), one stage file here, one row in stages.cc and
// one config section (common/config/run_config.h).
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "common/config/run_config.h"
#include "common/jobs/runtime.h"

namespace gtos::coord {

// What every stage is given.
struct StageContext {
  const config::RunConfig* config = nullptr;
  std::filesystem::path run_dir, deploy_dir, lut_path;
  jobs::JobExecutor* jobs = nullptr;  // null: threads in this process
  std::string run_id = "local";
  int workers = 2;                    // threads of the in-process executor
  int train_threads = 2;
  bool progress = true;
  std::filesystem::path model;        // race: the regret model (empty: the run's)
  std::string race_track;             // race: another track than run.track (empty: the run's)
};

struct Stage {
  std::string name;
  std::string summary;  // one line for --help
  std::function<void(const StageContext&)> run;
};

// Runs one stage, records its wall time in RUN_DIR/stage_times.json and, after the race and single
// stages, rewrites RUN_DIR/report.md and report.json.
void RunStage(const Stage& stage, const StageContext& c);

// In the default order (the order `--stages` runs them in is the order given).
const std::vector<Stage>& Stages();
// "synthesize,enumerate,train,race": every stage, in the default order.
std::string DefaultStages();
// The stages of a comma-separated list, in its order; throws gtos::Error naming an unknown one.
std::vector<const Stage*> ParseStages(const std::string& list);

}  // namespace gtos::coord
