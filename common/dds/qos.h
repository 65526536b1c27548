// Every topic's QoS, defined here and nowhere else (docs/layout.md#the-rules). Readers and writers
// take their topic's QoS; partitions separate runs.
//   worker_status  reliable, keep-last 1, volatile, writer liveliness AUTOMATIC with a 2 s lease
//                  (a killed worker is noticed in ~2 s), instances disposed when the writer goes
//   job, asset, progress, model
//                  reliable, keep-last 1 per instance, TRANSIENT_LOCAL with a durability-service
//                  history of 1 per instance (what a late joiner gets replayed), so a worker,
//                  monitor or race client started late catches up
//   task, result   reliable, KEEP_ALL on writer and reader (no sample dropped), volatile, writers
//                  block at most 10 s when the reader is behind
#pragma once

#include <memory>
#include <string>

#include <dds/dds.h>

namespace gtos::dds {

enum class TopicKind { kWorkerStatus, kJob, kAsset, kTask, kResult, kProgress, kModel };

struct QosDeleter {
  void operator()(dds_qos_t* q) const { dds_delete_qos(q); }
};
using Qos = std::unique_ptr<dds_qos_t, QosDeleter>;

Qos TopicQos(TopicKind kind);
Qos PartitionQos(const std::string& partition);

inline constexpr double kWorkerLivelinessLeaseS = 2.0;

// Partition names: one per run; workers' status in its own.
inline constexpr const char* kWorkersPartition = "gtos.workers";
inline constexpr const char* kAllRunsPartition = "gtos.run.*";
std::string RunPartition(const std::string& run_id);
// Why `run_id` cannot name a run (its partition), or "": 1-64 characters of [A-Za-z0-9._-]. A
// run id from the bus or the command line with '*' or '?' would be a partition wildcard and
// reach every run.
std::string WhyNotRunId(const std::string& run_id);

}  // namespace gtos::dds
