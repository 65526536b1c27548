// The DDS executor (docs/processes.md#the-dds-protocol, issue 8): runs a job's tasks on gtos-worker
// processes over Cyclone DDS, in the run's partition.
//
// Per job: the assets are published (transient-local, content-addressed) and the job announced
// (transient-local), so a worker that starts late catches up. Tasks are leased to workers
// that announce the same protocol and software version and the job's role, and only once that
// worker's task reader is matched (no assignment is sent into the void).
//
// Who a worker is (issue 25): a worker id is bound to the DDS participant that first announced
// it; another participant announcing the same id is ignored (logged once) while the first one
// lives, and only the bound participant's status, disposal or loss of liveliness counts.
// Leases: a worker holds at most one task more than it has returned (never more than the cores
// it announces), so a peer that announces many cores and returns nothing holds one task. A task
// is leased again when its worker is lost (liveliness or no heartbeat), and to another worker
// as well when its lease expires; a worker whose lease expired gets no new lease for a
// back-off that doubles with each expiry (reset by its next accepted result). A task that failed
// on a worker is leased to a worker that has not failed it, while there is one.
// Results: accepted only from a worker that holds a live lease of that task in this run, for
// that attempt, sent by that worker's participant; anything else (a result for a task nobody
// leased, a replay of another run's or attempt's result, a result under another worker's id)
// is dropped, logged once per sender, never stored and never counted against the task. The
// lease holder's result is checked (protocol version, SHA-256 of the payload, the kind's result
// check in the task registry): a rejected one is counted and the task leased again; a worker
// with kMaxRejected rejected results is excluded from the run. A task that fails (TASK_FAILED,
// or rejected) more than max_failures times fails the job with the reason. Accepted results are
// stored in the JobStore in their own transaction. Progress (done/total, rate, ETA, per-stage
// metrics) is published on gtos_progress twice a second.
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
  // A job whose worker (or trainer) holding a lease was lost fails when no eligible one comes
  // back within this long (0: waits for ever).
  double lost_timeout_s = 300.0;
  bool log = true;                  // one line per notable event on stderr
};

struct DdsExecutorStats {
  std::int64_t assigned = 0, stored = 0, duplicates = 0, rejected = 0, failed = 0, reassigned = 0, resumed = 0;
  std::int64_t dropped = 0;         // results from a participant without the task's lease
  std::int64_t recomputed = 0;      // stored results discarded because their job's inputs changed
  std::int64_t expired = 0;         // leases that expired
  double coordinator_cpu_s = 0.0;   // CPU time of the coordinator process spent in Run
  double wall_s = 0.0;
  double worker_compute_s = 0.0;    // sum of the workers' compute_s of stored results
};

// A worker whose lease holder sent this many rejected (malformed) results is excluded from the run.
inline constexpr int kMaxRejected = 3;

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
