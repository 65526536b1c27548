// gtos-coordinator: owns a run directory and drives the offline stages (DESIGN §3). Today:
// `run --stages synthesize` (population synthesis, issue 5) on an in-process thread pool.
#include <CLI/CLI.hpp>

#include <chrono>
#include <cstdio>
#include <exception>
#include <sstream>
#include <string>
#include <vector>

#include "common/core/error.h"
#include "coordinator/config.h"
#include "coordinator/enumerate.h"
#include "coordinator/synthesize.h"

#ifndef GTOS_DEPLOY_DIR
#define GTOS_DEPLOY_DIR "deploy"
#endif

namespace {

constexpr const char* kStages[] = {"synthesize", "enumerate"};

std::vector<std::string> SplitStages(const std::string& list) {
  std::vector<std::string> out;
  std::stringstream ss(list);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (item.empty()) continue;
    bool known = false;
    for (const char* k : kStages) known = known || item == k;
    if (!known) throw gtos::Error("--stages: unknown stage '" + item + "' (known: synthesize, enumerate)");
    out.push_back(item);
  }
  if (out.empty()) throw gtos::Error("--stages: give at least one stage (known: synthesize, enumerate)");
  return out;
}

int Run(const std::string& config_path, const std::string& run_dir, const std::string& stages, int workers,
        const std::string& deploy_dir, bool quiet) {
  const std::vector<std::string> list = SplitStages(stages);
  const gtos::coord::CoordinatorConfig config = gtos::coord::LoadConfig(config_path);
  gtos::coord::PrepareRunDir(config, run_dir);
  for (const std::string& stage : list) {
    if (stage == "synthesize") {
      gtos::coord::SynthesisOptions o;
      o.run_dir = run_dir;
      o.deploy_dir = deploy_dir;
      o.workers = workers;
      o.progress = !quiet;
      const auto t0 = std::chrono::steady_clock::now();
      const gtos::coord::SynthesisSummary s = gtos::coord::RunSynthesis(config, o);
      const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      std::string dpp;
      for (int d : s.dpp_sizes) dpp += (dpp.empty() ? "" : ", ") + std::to_string(d);
      std::fprintf(stderr,
                   "synthesize: %d generations (%d in this call) in %.1f s on %d workers; P_all %d, P_pf %d, "
                   "P_no %d, DPP [%s]; outputs in %s\n",
                   s.generations_done, s.generations_run, wall, workers, s.p_all, s.p_pf, s.p_no, dpp.c_str(),
                   run_dir.c_str());
    } else if (stage == "enumerate") {
      gtos::coord::EnumerationOptions o;
      o.run_dir = run_dir;
      o.deploy_dir = deploy_dir;
      o.workers = workers;
      o.progress = !quiet;
      const gtos::coord::EnumerationSummary s = gtos::coord::RunEnumeration(config, o);
      std::fprintf(stderr,
                   "enumerate: %d trees, %lld games, %lld segments simulated (full replay: %lld), NashConv mean "
                   "%.2e max %.2e m, %lld dataset rows, %.1f s (%.1f games/s); outputs in %s/dataset\n",
                   s.trees, static_cast<long long>(s.games), static_cast<long long>(s.segments_simulated),
                   static_cast<long long>(s.segments_naive), s.mean_nash_conv, s.max_nash_conv,
                   static_cast<long long>(s.dataset_rows), s.seconds,
                   s.seconds > 0 ? static_cast<double>(s.games) / s.seconds : 0.0, run_dir.c_str());
    }
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"gtos-coordinator: owns a GTOS run directory and drives its offline stages.\n"
               "Run `gtos-coordinator run --help` for the options."};
  app.require_subcommand(1);
  CLI::App* run = app.add_subcommand("run", "Run stages of a run (resumes a run directory where it stopped)");
  std::string config, run_dir, stages = "synthesize", deploy = GTOS_DEPLOY_DIR;
  int workers = 2;
  bool quiet = false;
  run->add_option("--config", config, "Run configuration (strict YAML; see deploy/presets/)")->required();
  run->add_option("--run-dir", run_dir, "Run directory (created; config.yaml and outputs go here)")->required();
  run->add_option("--stages", stages, "Comma-separated stages to run, in order (known: synthesize, enumerate)")
      ->capture_default_str();
  run->add_option("--workers", workers, "Evaluation threads (results do not depend on it)")
      ->capture_default_str()
      ->check(CLI::Range(1, 1024));
  run->add_option("--deploy-dir", deploy, "Where shipped tracks live (run.track by name)")->capture_default_str();
  run->add_flag("--quiet", quiet, "No progress output on stderr");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    if (run->parsed()) return Run(config, run_dir, stages, workers, deploy, quiet);
  } catch (const gtos::Error& e) {
    std::fprintf(stderr, "gtos-coordinator: error: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gtos-coordinator: internal error: %s\n", e.what());
    return 70;
  }
  return 1;
}
