// The coordinator's part of a stage unit (common/config/stage.h holds the rest): what a stage's
// Run is given, and how its file registers it.
//
// A stage's coordinator file (coordinator/<name>_stage.cc or the like) defines
//   <Summary> Run...(const StageContext&)          plans the stage, runs its jobs on c.jobs,
//                                                  writes its outputs, returns a typed summary
//   void Print...(const <Summary>&, const StageContext&, double wall_s)   its summary line
// and, inside namespace gtos::coord,
//   GTOS_STAGE_RUN(<name>) { return StageRunOf<Summary>(Run..., Print...); }
// (a stage that reads the population checks it first: VerifyPopulation, coordinator/synthesize.h).
// Its gtos_stage_run(<name> <sources>) line in coordinator/CMakeLists.txt compiles the file into
// gtos_coordinator_lib and lists it for the generated registration (cmake/GtosStage.cmake).
#pragma once

#include <chrono>
#include <filesystem>
#include <functional>
#include <string>

#include "common/config/run_config.h"
#include "common/jobs/runtime.h"

namespace gtos::coord {

// What every stage is given.
struct StageContext {
  const config::RunConfig* config = nullptr;
  std::filesystem::path run_dir, deploy_dir;
  std::filesystem::path lut_path;     // spiral table; empty: SpiralLut::DefaultPath()
  jobs::JobExecutor* jobs = nullptr;  // not owned; null: threads in this process
  std::string run_id = "local";       // jobs are "<run_id>/<stage>/<n>"
  int workers = 2;                    // threads of the in-process executor (and of PPO's envs)
  int train_threads = 2;              // threads of a training (its results do not depend on them)
  bool progress = true;               // progress bars / lines on stderr
  std::filesystem::path model;        // race: the regret model (empty: the run's)
  std::string race_track;             // race: another track than race.tracks (empty: those)
};

// A stage's Run as the stage table holds it: runs the stage and prints its summary line.
struct StageRun {
  std::function<void(const StageContext& c, double* wall_s)> run;
};

template <class Summary, class RunFn, class PrintFn>
StageRun StageRunOf(RunFn run, PrintFn print) {
  return {[run, print](const StageContext& c, double* wall_s) {
    const auto t0 = std::chrono::steady_clock::now();
    const Summary s = run(c);
    *wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    print(s, c, *wall_s);
  }};
}

}  // namespace gtos::coord

// Defines the registration of a stage's Run: GTOS_STAGE_RUN(race) { return StageRunOf<...>(...); }
// inside namespace gtos::coord.
#define GTOS_STAGE_RUN(name) StageRun GtosStageRun_##name()
