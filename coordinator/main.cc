// gtos-coordinator: owns a run directory and drives the offline stages (docs/processes.md):
// `run --stages ...` (the stage table: coordinator/stages.h) on an in-process thread pool
// (--executor local) or on gtos-worker / gtos-trainer --watch processes over Cyclone DDS
// (--executor dds). See README.md.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <exception>
#include <filesystem>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/config/run_config.h"
#include "common/core/cli_checks.h"
#include "common/core/csv.h"
#include "common/core/error.h"
#include "common/core/file.h"
#include "common/core/install_dirs.h"
#include "common/core/process.h"
#include "common/dds/dds.h"
#include "common/dds/qos.h"
#include "common/io/atomic_file.h"
#include "common/tasks/register.h"
#include "coordinator/dds_executor.h"
#include "coordinator/job_store.h"
#include "coordinator/run_dir.h"
#include "coordinator/stages.h"

namespace {

struct Cli {
  std::string config, run_dir, stages = gtos::coord::DefaultStages(), deploy = gtos::DefaultDeployDir().string(), executor = "local", run_id,
      model, race_track;
  int workers = 2;
  int train_threads = 2;
  long parent_pid = 0;
  bool quiet = false;
  gtos::coord::DdsExecutorOptions dds;
};

int Run(const Cli& cli) {
  if (cli.parent_pid != 0) gtos::ExitWithParent(cli.parent_pid);  // started by gtos run: end with it
  const std::string& run_dir = cli.run_dir;
  const int workers = cli.workers;
  const bool quiet = cli.quiet;
  const std::vector<const gtos::coord::Stage*> list = gtos::coord::ParseStages(cli.stages);
  const gtos::config::RunConfig config = gtos::config::LoadConfig(cli.config);
  // The run directory's config.yaml is an output (canonical form): given as --config it must
  // already be that form, else writing it would change the input.
  if (gtos::SameFile(cli.config, std::filesystem::path(run_dir) / "config.yaml") &&
      gtos::ReadFileText(cli.config) != gtos::config::ToYaml(config)) {
    throw gtos::Error(cli.config + ": --config is the run directory's own config.yaml, which the run rewrites in "
                      "canonical form; pass the original config file (or restore this one)");
  }
  const std::string run_id = cli.run_id.empty() ? gtos::coord::DefaultRunId(config, run_dir) : cli.run_id;
  if (const std::string why = gtos::dds::WhyNotRunId(run_id); !why.empty()) {
    throw gtos::Error("--run-id '" + gtos::OneLine(run_id) + "' " + why);
  }
  // Everything the stages will read that can be checked now is checked before the run
  // directory is created or touched: a bad track or model name writes nothing.
  gtos::config::ResolveTrack(config.run.track, cli.deploy);
  if (!cli.race_track.empty()) gtos::config::ResolveTrack(cli.race_track, cli.deploy);
  if (!cli.model.empty()) gtos::RequireRegularFile(cli.model, "--model");
  // The job store is checked before the run directory is touched: a directory, a symlink (loop)
  // or a file that is not an SQLite database in its place writes nothing.
  if (cli.executor == "dds") gtos::coord::JobStore::CheckPath(std::filesystem::path(run_dir) / "jobs.sqlite");
  gtos::coord::PrepareRunDir(config, run_dir);
  gtos::tasks::RegisterAllTasks();  // the in-process executor runs them; the DDS one checks their results
  const std::string& deploy_dir = cli.deploy;
  std::unique_ptr<gtos::dds::Participant> participant;
  std::unique_ptr<gtos::coord::JobStore> store;
  std::unique_ptr<gtos::coord::DdsJobExecutor> dds;
  if (cli.executor == "dds") {
    participant = std::make_unique<gtos::dds::Participant>();
    store = std::make_unique<gtos::coord::JobStore>(std::filesystem::path(run_dir) / "jobs.sqlite");
    gtos::coord::DdsExecutorOptions o = cli.dds;
    o.log = !quiet;
    dds = std::make_unique<gtos::coord::DdsJobExecutor>(participant.get(), store.get(), run_id, o);
    std::fprintf(stderr, "gtos-coordinator: run %s on DDS domain %s (partition %s), job store %s\n", run_id.c_str(),
                 participant->domain_label().c_str(), gtos::dds::RunPartition(run_id).c_str(), store->path().c_str());
  }
  gtos::coord::StageContext ctx;
  ctx.config = &config;
  ctx.run_dir = run_dir;
  ctx.deploy_dir = deploy_dir;
  ctx.jobs = dds.get();
  ctx.run_id = run_id;
  ctx.workers = workers;
  ctx.train_threads = cli.train_threads;
  ctx.progress = !quiet;
  ctx.model = cli.model;
  ctx.race_track = cli.race_track;
  for (const gtos::coord::Stage* stage : list) gtos::coord::RunStage(*stage, ctx);
  if (dds) {
    const gtos::coord::DdsExecutorStats& st = dds->stats();
    const double tasks = static_cast<double>(st.stored);
    nlohmann::json j = {{"run_id", run_id},
                        {"tasks_assigned", st.assigned},
                        {"results_stored", st.stored},
                        {"results_resumed_from_store", st.resumed},
                        {"duplicates_ignored", st.duplicates},
                        {"results_rejected", st.rejected},
                        {"results_dropped", st.dropped},
                        {"results_recomputed", st.recomputed},
                        {"leases_expired", st.expired},
                        {"tasks_failed", st.failed},
                        {"tasks_reassigned", st.reassigned},
                        {"wall_s", st.wall_s},
                        {"tasks_per_s", st.wall_s > 0 ? tasks / st.wall_s : 0.0},
                        {"coordinator_cpu_s", st.coordinator_cpu_s},
                        {"coordinator_cpu_ms_per_task", tasks > 0 ? 1e3 * st.coordinator_cpu_s / tasks : 0.0},
                        {"worker_compute_s", st.worker_compute_s}};
    gtos::io::WriteJsonAtomic(std::filesystem::path(run_dir) / "executor_report.json", j);
    std::fprintf(stderr,
                 "gtos-coordinator: DDS executor: %lld results stored (%lld resumed, %lld duplicates ignored, %lld "
                 "rejected, %lld dropped from participants without the lease, %lld reassigned), %.2f tasks/s, "
                 "coordinator CPU %.2f ms per task\n",
                 static_cast<long long>(st.stored), static_cast<long long>(st.resumed),
                 static_cast<long long>(st.duplicates), static_cast<long long>(st.rejected),
                 static_cast<long long>(st.dropped), static_cast<long long>(st.reassigned), st.wall_s > 0 ? tasks / st.wall_s : 0.0,
                 tasks > 0 ? 1e3 * st.coordinator_cpu_s / tasks : 0.0);
  }
  return 0;
}

// `gtos-coordinator stages`: the stage table as the registry holds it.
int ListStages() {
  for (const gtos::coord::Stage& s : gtos::coord::Stages()) {
    const gtos::config::Stage& d = *s.declared;
    std::string kinds;
    for (const gtos::config::StageKind& k : d.kinds) kinds += (kinds.empty() ? "" : ", ") + k.kind + " (" + k.role + ")";
    std::string report;
    for (const auto& [hook, on] : {std::pair<const char*, bool>{"collect", static_cast<bool>(d.report.collect)},
                                   {"tables", static_cast<bool>(d.report.tables)},
                                   {"summary", static_cast<bool>(d.report.summary)},
                                   {"compare", static_cast<bool>(d.report.compare)},
                                   {"details", static_cast<bool>(d.report.details)}}) {
      if (on) report += (report.empty() ? "" : ", ") + std::string(hook);
    }
    std::printf("%s: %s\n  config section: %s; seed stream: %s; task kinds: %s; report: %s%s\n", d.name.c_str(),
                d.summary.c_str(), d.section.make ? (d.name + ":").c_str() : "none",
                d.seed_stream != 0 ? std::to_string(d.seed_stream).c_str() : "none", kinds.empty() ? "none" : kinds.c_str(),
                report.empty() ? "none" : report.c_str(), d.updates_report ? " (rewrites report.md after it)" : "");
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"gtos-coordinator: owns a GTOS run directory and drives its offline stages.\n"
               "Run `gtos-coordinator run --help` for the options, `gtos-coordinator stages` for the stages."};
  app.require_subcommand(1);
  CLI::App* run = app.add_subcommand("run", "Run stages of a run (resumes a run directory where it stopped)");
  Cli c;
  run->add_option("--config", c.config, "Run configuration (strict YAML; see deploy/presets/)")->required();
  run->add_option("--run-dir", c.run_dir, "Run directory (created; config.yaml and outputs go here)")->required();
  run->add_option("--stages", c.stages, "Comma-separated stages to run, in order (known: " + gtos::coord::DefaultStages() + ")")
      ->capture_default_str();
  run->add_option("--executor", c.executor,
                  "local: threads in this process; dds: gtos-worker processes over Cyclone DDS (results are "
                  "identical)")
      ->capture_default_str()
      ->check(CLI::IsMember({"local", "dds"}));
  run->add_option("--workers", c.workers, "Evaluation threads of the local executor (results do not depend on it)")
      ->capture_default_str()
      ->check(CLI::Range(1, 1024));
  run->add_option("--train-threads", c.train_threads, "Threads of the train stage (the model does not depend on them)")
      ->capture_default_str()
      ->check(CLI::Range(1, 64));
  run->add_option("--model", c.model, "race: the regret model (default RUN_DIR/model/regret_mlp.gtosnn)");
  run->add_option("--race-track", c.race_track,
                  "race: race on this track instead of run.track (an unseen map; outputs in RUN_DIR/race_<name>/)");
  run->add_option("--run-id", c.run_id, "The run's id on the bus (default: from the config hash and run directory)");
  run->add_option("--lease-s", c.dds.lease_s, "dds: lease a task again when it is not back after this long")
      ->capture_default_str()
      ->check(gtos::cli::FiniteRange(1e-3, 1e7));
  run->add_option("--worker-timeout-s", c.dds.worker_timeout_s, "dds: a worker without heartbeat this long is lost")
      ->capture_default_str()
      ->check(gtos::cli::FiniteRange(1e-3, 1e7));
  run->add_option("--lost-timeout-s", c.dds.lost_timeout_s,
                  "dds: fail a job when the worker or trainer holding its task is lost and none comes back this long "
                  "(0: wait for ever)")
      ->capture_default_str()
      ->check(gtos::cli::FiniteRange(0.0, 1e7));
  run->add_option("--max-failures", c.dds.max_failures, "dds: failures of one task before the job fails")
      ->capture_default_str()
      ->check(CLI::Range(0, 1000));
  run->add_option("--deploy-dir", c.deploy, "Where shipped tracks live (run.track by name)")->capture_default_str();
  run->add_option("--parent-pid", c.parent_pid, "Stop when this process (the gtos run that started it) dies");
  run->add_flag("--quiet", c.quiet, "No progress output on stderr");
  CLI::App* list = app.add_subcommand("stages", "List the stages: config section, seed stream, task kinds, report");
  if (const auto rc = gtos::cli::Parse(app, argc, argv, "gtos-coordinator")) return *rc;
  try {
    if (run->parsed()) return Run(c);
    if (list->parsed()) return ListStages();
  } catch (const gtos::Error& e) {
    std::fprintf(stderr, "gtos-coordinator: error: %s\n", gtos::OneLine(e.what()).c_str());
    return 1;
  } catch (const std::filesystem::filesystem_error& e) {  // a path that cannot be created or read
    std::fprintf(stderr, "gtos-coordinator: error: %s (check the path and its permissions)\n", gtos::OneLine(e.what()).c_str());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gtos-coordinator: internal error: %s\n", gtos::OneLine(e.what()).c_str());
    return 70;
  }
  return 1;
}
