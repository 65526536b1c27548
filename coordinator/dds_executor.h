// The DDS executor (docs/processes.md#the-dds-protocol, issue 8): runs a job's tasks on gtos-worker
// processes over Cyclone DDS, in the run's partition.
//
// Per job: the assets are published (transient-local, content-addressed) and the job announced
// (transient-local), so a worker that starts late catches up. Tasks are leased to workers
// that announce the same protocol and software version and the job's role, at most `cores`
// at a time each, and only once that worker's task reader is matched (no assignment is sent
// into the void). A task is leased again when its worker loses liveliness or stops sending
// heartbeats, or when the lease expires. Results are checked (protocol version, job, task
// range, SHA-256 of the payload, the kind's result check in the task registry) and stored in the JobStore in their own
// transaction; a rejected result is counted and its task rerun; a late duplicate is ignored;
// a task that fails (TASK_FAILED, or rejected) more than max_failures times fails the job
// with the reason. Progress (done/total, rate, ETA, per-stage metrics) is published on
// gtos_progress twice a second.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>

#include "common/dds/dds.h"
#include "common/jobs/runtime.h"
#include "coordinator/job_store.h"

namespace gtos::coord {

struct DdsExecutorOptions {
  double lease_s = 1800.0;          // a task not back after this long is leased again
  double worker_timeout_s = 6.0;    // no heartbeat for this long: the worker is lost
  int max_failures = 3;             // failures of one task before the job fails
  double no_worker_warning_s = 10.0;  // say so on stderr when no eligible worker is seen
  bool log = true;                  // one line per notable event on stderr
};

struct DdsExecutorStats {
  std::int64_t assigned = 0, stored = 0, duplicates = 0, rejected = 0, failed = 0, reassigned = 0, resumed = 0;
  double coordinator_cpu_s = 0.0;   // CPU time of the coordinator process spent in Run
  double wall_s = 0.0;
  double worker_compute_s = 0.0;    // sum of the workers' compute_s of stored results
};

class DdsJobExecutor : public jobs::JobExecutor {
 public:
  DdsJobExecutor(dds::Participant* participant, JobStore* store, std::string run_id, DdsExecutorOptions options);
  ~DdsJobExecutor() override;
  std::vector<std::string> Run(const jobs::JobSpec& job, const std::vector<std::string>& payloads,
                               const jobs::ProgressFn& progress) override;
  const DdsExecutorStats& stats() const { return stats_; }
  void SetStageMetrics(const std::string& metrics_json) override { metrics_ = metrics_json; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  DdsExecutorStats stats_;
  std::string metrics_ = "{}";
};

}  // namespace gtos::coord
