// The serving half of the job protocol (docs/processes.md#the-dds-protocol), shared by gtos-worker
// and gtos-trainer
// --watch: it knows no concrete task kind, only the registry (common/jobs/runtime.h), and runs
// the tasks of the kinds its program registered. Stateless. It announces itself (id, host,
// cores, build, role) on gtos_worker_status every half second, learns jobs and their assets from the bus
// (transient-local: a worker started late catches up; no shared filesystem), runs the tasks
// leased to it — one per thread — and publishes each result with the SHA-256 of its payload.
// A job's constant model (track, line, spiral table, population…) is built once per process
// from the job's spec and assets and kept for the next job of the same spec (every CMA-ES
// generation). It holds results until a coordinator's result reader is matched, so it
// survives a coordinator restart; tasks of a job announced inactive are dropped.
//
// gtos-trainer --watch serves with role "trainer" (the coordinator gives it only train tasks).
#pragma once

#include <atomic>
#include <filesystem>
#include <functional>
#include <string>

#include "common/dds/dds.h"

namespace gtos::dds {

struct TaskServerOptions {
  std::string id;                    // empty: "<host>-<pid>"
  std::string role = "worker";       // "worker" or "trainer"
  int threads = 1;                   // tasks run at once (= cores announced)
  std::filesystem::path cache_dir;   // assets and job folders; empty: $GTOS_CACHE_DIR/worker or ~/.cache/gtos/worker
  std::filesystem::path lut_path;    // spiral table; empty: SpiralLut::DefaultPath()
  // Test-only fault injection, "<kind>:<n>": the n-th result (1-based) of this process is
  // corrupt:  its payload altered after the checksum, version: sent with another protocol
  // version, fail: reported as TASK_FAILED; "die:<n>": the process kills itself (SIGKILL) when
  // its n-th task starts, holding that task's lease.
  std::string fault;
  long max_tasks = -1;               // exit after this many results (tests); -1: never
  std::size_t max_asset_bytes = std::size_t{1} << 30;  // larger assets are ignored (and so is their job)
  // Serve only this run (--run-id): jobs, assets and tasks are read from its partition alone, so
  // a coordinator of another run never matches this server's task reader and leases it nothing
  // (the private workers of `gtos run`). Empty: every run on the bus (a cluster's workers).
  std::string run_id;
  bool log = true;
  // Called on the worker's main thread after a successful result was sent (the trainer
  // publishes the model here), with the job and the result payload.
  std::function<void(Participant&, const JobAnnouncement&, const std::string& payload)> on_result;
};

// Runs until *stop becomes true (signal) or max_tasks results were sent. Returns the exit code.
int ServeTasks(const TaskServerOptions& options, const std::atomic<bool>* stop);

// Installs SIGINT/SIGTERM handlers that set the returned flag.
const std::atomic<bool>* InstallStopSignals();

}  // namespace gtos::dds
