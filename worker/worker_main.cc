// gtos-worker: a stateless rollout worker on the DDS bus: it serves the worker task kinds
// (common/tasks/register.h) through the task server (common/dds/task_server.h).
#include <CLI/CLI.hpp>

#include <cstdio>
#include <exception>
#include <filesystem>
#include <thread>

#include "common/core/cli_checks.h"
#include "common/core/error.h"
#include "common/core/process.h"
#include "common/dds/task_server.h"
#include "common/tasks/register.h"

int main(int argc, char** argv) {
  CLI::App app{"gtos-worker: runs GTOS tasks (population rollouts, game subtrees) leased by a gtos-coordinator over "
               "Cyclone DDS.\nThe network is $CYCLONEDDS_URI (deploy/dds/*.xml), the domain $GTOS_DDS_DOMAIN. "
               "Stops on SIGINT/SIGTERM."};
  gtos::dds::TaskServerOptions o;
  o.threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  std::string cache, lut;
  bool quiet = false;
  long parent_pid = 0;
  app.add_option("--threads", o.threads, "Tasks run at once (announced as cores)")->capture_default_str()->check(CLI::Range(1, 1024));
  app.add_option("--id", o.id, "Worker id on the bus (default <host>-<pid>)");
  app.add_option("--run-id", o.run_id, "Serve only this run (its coordinator's --run-id); default: every run on the bus");
  app.add_option("--cache", cache, "Asset cache folder (default $GTOS_CACHE_DIR/worker or ~/.cache/gtos/worker)");
  app.add_option("--lut", lut, "Spiral table file (default: the shared cache)");
  app.add_option("--max-tasks", o.max_tasks, "Exit after sending this many results (-1: never)")->capture_default_str();
  app.add_option("--fault", o.fault, "TEST ONLY: corrupt:N | version:N | fail:N spoils this process's N-th result; die:N kills it (SIGKILL) when its N-th task starts");
  int max_asset_mib = 1024;
  app.add_option("--max-asset-mib", max_asset_mib, "Ignore assets larger than this (MiB)")->capture_default_str()->check(CLI::Range(1, 65536));
  app.add_option("--parent-pid", parent_pid, "Stop when this process (the gtos run that started this worker) dies");
  app.add_flag("--quiet", quiet, "No log lines on stderr");
  if (const auto rc = gtos::cli::Parse(app, argc, argv, "gtos-worker")) return *rc;
  o.cache_dir = cache;
  o.lut_path = lut;
  o.log = !quiet;
  o.max_asset_bytes = static_cast<std::size_t>(max_asset_mib) << 20;
  try {
    const std::atomic<bool>* stop = gtos::dds::InstallStopSignals();
    if (parent_pid != 0) gtos::ExitWithParent(parent_pid);
    gtos::tasks::RegisterWorkerTasks();
    return gtos::dds::ServeTasks(o, stop);
  } catch (const gtos::Error& e) {
    std::fprintf(stderr, "gtos-worker: error: %s\n", gtos::OneLine(e.what()).c_str());
    return 1;
  } catch (const std::filesystem::filesystem_error& e) {  // a path that cannot be created or read
    std::fprintf(stderr, "gtos-worker: error: %s (check the path and its permissions)\n", gtos::OneLine(e.what()).c_str());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gtos-worker: internal error: %s\n", gtos::OneLine(e.what()).c_str());
    return 70;
  }
}
