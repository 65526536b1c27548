// gtos-trainer: fits the counterfactual-regret approximator g_φ on a run's regret dataset
// (issue 7) and writes the model, its sidecar, the effective config and the training curve into
// a run directory. See trainer/README.md.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <exception>
#include <filesystem>
#include <iostream>
#include <optional>
#include <string>
#include <string_view>

#include "common/core/cli_checks.h"
#include "common/core/error.h"
#include "common/core/process.h"
#include "common/dds/task_server.h"
#include "common/regret/fit.h"
#include "trainer/watch.h"
#if GTOS_HAVE_RL
#include "trainer/ppo_command.h"
#endif

int main(int argc, char** argv) {
#if GTOS_HAVE_RL
  // `gtos-trainer ppo ...` / `gtos-trainer ppo-eval ...` (issue 15): PPO, in trainer/ppo_command.cc.
  if (argc > 1 && std::string_view(argv[1]) == "ppo") return gtos::trainer::PpoMain(argc - 1, argv + 1);
  if (argc > 1 && std::string_view(argv[1]) == "ppo-eval") return gtos::trainer::PpoEvalMain(argc - 1, argv + 1);
#endif
  CLI::App app{"gtos-trainer: trains the regret MLP (40 -> 2048 -> 1 by default) on RUN_DIR/dataset and writes\n"
               "OUT/model/regret_mlp.gtosnn (+ .json sidecar, train_config.yaml, history.csv) and\n"
               "OUT/figures/training_curve.png.\n"
               "With --watch it serves the DDS bus instead: it takes the train jobs of coordinators (the dataset\n"
               "arrives over the bus), returns the model to the coordinator and publishes it on gtos_model for\n"
               "race clients (gtos pull-model); it keeps serving until SIGINT/SIGTERM.\n"
               "gtos-trainer ppo --help / gtos-trainer ppo-eval --help: PPO policies for the single-agent comparison."};
  gtos::regret::FitOptions o;
  std::string dataset, out, config;
  std::optional<int> epochs;
  std::optional<std::uint64_t> seed;
  bool json = false, quiet = false, watch = false;
  gtos::trainer::WatchOptions w;
  auto* o_dataset =
      app.add_option("--dataset", dataset, "Run directory whose dataset/ holds regret_dataset.json (or that folder)");
  auto* o_out = app.add_option("--out", out, "Output run directory (model/ and figures/ are written there)");
  auto* o_watch = app.add_flag("--watch", watch, "Serve train jobs from the DDS bus and publish the models");
  o_watch->excludes(o_dataset)->excludes(o_out);
  app.add_option("--id", w.id, "--watch: id on the bus (default <host>-<pid>)");
  app.add_option("--cache", w.cache_dir, "--watch: asset cache folder (default $GTOS_CACHE_DIR/worker)");
  app.add_option("--run-id", w.run_id, "--watch: serve only this run (its coordinator's --run-id); default: every run");
  long parent_pid = 0;
  app.add_option("--parent-pid", parent_pid, "--watch: stop when this process (the gtos run that started it) dies");
  app.add_option("--fault", w.fault, "--watch, TEST ONLY: die:N kills this process (SIGKILL) when its N-th task starts; "
                 "corrupt:N | version:N | fail:N spoil its N-th result");
  app.add_option("--model-name", w.model_name, "--watch: name the models are published under")->capture_default_str();
  app.add_option("--config", config, "A run config (deploy/presets/) or a YAML file with only a train: section (strict keys)");
  app.add_option("--epochs", epochs, "Override train.epochs")->check(CLI::Range(1, 1000000));
  app.add_option("--seed", seed, "Override train.seed (init, shuffling, tree split)");
  app.add_option("--threads", o.threads, "Threads running the batch slices (results do not depend on it)")
      ->capture_default_str()
      ->check(CLI::Range(1, 64));
  app.add_flag("--json", json, "Print the metrics (the model sidecar) as JSON on stdout");
  app.add_flag("--quiet", quiet, "No per-epoch progress lines on stderr");
  if (const auto rc = gtos::cli::Parse(app, argc, argv, "gtos-trainer")) return *rc;
  if (!watch && (dataset.empty() || out.empty())) {
    std::fprintf(stderr, "gtos-trainer: error: --dataset and --out are required (or --watch); see --help\n");
    return 2;
  }
  o.dataset = dataset;
  o.out = out;
  o.config = config;
  o.epochs = epochs;
  o.seed = seed;
  o.progress = !quiet;
  try {
    if (watch) {
      w.log = !quiet;
      if (parent_pid != 0) {
        gtos::dds::InstallStopSignals();  // the SIGTERM of the parent's death stops it cleanly
        gtos::ExitWithParent(parent_pid);
      }
      return gtos::trainer::RunWatch(w);
    }
    const nlohmann::json m = gtos::regret::FitRegretModel(o);
    const nlohmann::json& v = m["validation"];
    const nlohmann::json& c = m["baselines"]["constant_per_action"];
    const nlohmann::json& r = m["baselines"]["uniform_random"];
    std::fprintf(stderr,
                 "gtos-trainer: %d epochs in %.1f s; held-out (%d trees, %d infosets): L1 %.4f m, argmax agreement "
                 "%.3f (constant %.3f, random %.3f), regret given up %.4f m (constant %.4f, random %.4f); model in "
                 "%s/model\n",
                 m["training"]["epochs_run"].get<int>(), m["training"]["wall_s"].get<double>(),
                 static_cast<int>(m["split"]["val_trees"].size()), v["infosets"].get<int>(), v["l1_m"].get<double>(),
                 v["argmax_agreement"].get<double>(), c["argmax_agreement"].get<double>(),
                 r["argmax_agreement"].get<double>(), v["regret_given_up_mean_m"].get<double>(),
                 c["regret_given_up_mean_m"].get<double>(), r["regret_given_up_mean_m"].get<double>(), out.c_str());
    if (json) std::cout << m.dump(2) << "\n";
    return 0;
  } catch (const gtos::Error& e) {
    std::fprintf(stderr, "gtos-trainer: error: %s\n", gtos::OneLine(e.what()).c_str());
    return 1;
  } catch (const std::filesystem::filesystem_error& e) {  // a path that cannot be created or read
    std::fprintf(stderr, "gtos-trainer: error: %s (check the path and its permissions)\n", gtos::OneLine(e.what()).c_str());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gtos-trainer: internal error: %s\n", gtos::OneLine(e.what()).c_str());
    return 70;
  }
}
