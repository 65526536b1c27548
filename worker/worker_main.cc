// gtos-worker: a stateless rollout worker on the DDS bus: it serves the worker task kinds
// (common/tasks/register.h) through the task server (common/dds/task_server.h).
#include <CLI/CLI.hpp>

#include <cstdio>
#include <exception>
#include <thread>

#include "common/core/error.h"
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
  app.add_option("--threads", o.threads, "Tasks run at once (announced as cores)")->capture_default_str()->check(CLI::Range(1, 1024));
  app.add_option("--id", o.id, "Worker id on the bus (default <host>-<pid>)");
  app.add_option("--cache", cache, "Asset cache folder (default $GTOS_CACHE_DIR/worker or ~/.cache/gtos/worker)");
  app.add_option("--lut", lut, "Spiral table file (default: the shared cache)");
  app.add_option("--max-tasks", o.max_tasks, "Exit after sending this many results (-1: never)")->capture_default_str();
  app.add_option("--fault", o.fault, "TEST ONLY: corrupt:N | version:N | fail:N spoils this process's N-th result");
  int max_asset_mib = 1024;
  app.add_option("--max-asset-mib", max_asset_mib, "Ignore assets larger than this (MiB)")->capture_default_str()->check(CLI::Range(1, 65536));
  app.add_flag("--quiet", quiet, "No log lines on stderr");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  o.cache_dir = cache;
  o.lut_path = lut;
  o.log = !quiet;
  o.max_asset_bytes = static_cast<std::size_t>(max_asset_mib) << 20;
  try {
    gtos::tasks::RegisterWorkerTasks();
    return gtos::dds::ServeTasks(o, gtos::dds::InstallStopSignals());
  } catch (const gtos::Error& e) {
    std::fprintf(stderr, "gtos-worker: error: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gtos-worker: internal error: %s\n", e.what());
    return 70;
  }
}
