// The idl/ messages as C++ values (std::string, std::vector) and, per message type, its topic:
// name, QoS kind, the generated descriptor and the conversions to and from the generated C
// struct. Conversions to C borrow the C++ value's storage (no copies before dds_write).
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "common/dds/qos.h"

extern "C" {
#include "gtos.h"
}

namespace gtos::dds {

inline constexpr std::uint32_t kProtocolVersion = gtos_PROTOCOL_VERSION;

struct WorkerStatus {
  std::string worker_id;
  std::uint32_t protocol_version = kProtocolVersion;
  std::string software_version, host;
  std::uint32_t cores = 0, busy = 0;
  std::uint64_t tasks_done = 0;
  std::string role = "worker";
};

struct AssetRef {
  std::string name, sha256;
};

struct JobAnnouncement {
  std::string job_id;
  std::uint32_t protocol_version = kProtocolVersion;
  std::string run_id, kind, spec;
  std::vector<AssetRef> assets;
  std::uint32_t num_tasks = 0;
  bool active = true;
};

struct Asset {
  std::string asset_id;
  std::uint32_t protocol_version = kProtocolVersion;
  std::string data;
};

struct TaskAssignment {
  std::uint32_t protocol_version = kProtocolVersion;
  std::string job_id;
  std::uint32_t task_id = 0, attempt = 0;
  std::string worker_id;
  std::string payload;
};

struct TaskResult {
  std::uint32_t protocol_version = kProtocolVersion;
  std::string job_id;
  std::uint32_t task_id = 0, attempt = 0;
  std::string worker_id;
  bool ok = true;
  std::string error;
  std::string payload;
  std::string sha256;
  double compute_s = 0.0;
};

struct JobProgress {
  std::string job_id;
  std::uint32_t protocol_version = kProtocolVersion;
  std::string run_id, stage;
  std::uint32_t done = 0, total = 0;
  double rate = 0.0, eta_s = 0.0;
  std::string state, metrics;
};

struct Model {
  std::string name;
  std::uint32_t protocol_version = kProtocolVersion;
  std::uint64_t version = 0;
  std::string run_id, metrics, blob, sha256;
};

template <class M>
struct Topic;  // specialised below

#define GTOS_DDS_TOPIC(M, CTYPE, NAME, KIND)                                     \
  template <>                                                                    \
  struct Topic<M> {                                                              \
    using C = CTYPE;                                                             \
    static constexpr const char* kName = NAME;                                   \
    static constexpr TopicKind kKind = KIND;                                     \
    static const dds_topic_descriptor_t* Descriptor() { return &CTYPE##_desc; } \
    static M FromC(const C& c);                                                  \
    static void WithC(const M& m, const std::function<void(const C&)>& fn);      \
  };

GTOS_DDS_TOPIC(WorkerStatus, gtos_WorkerStatus, "gtos_worker_status", TopicKind::kWorkerStatus)
GTOS_DDS_TOPIC(JobAnnouncement, gtos_JobAnnouncement, "gtos_job", TopicKind::kJob)
GTOS_DDS_TOPIC(Asset, gtos_Asset, "gtos_asset", TopicKind::kAsset)
GTOS_DDS_TOPIC(TaskAssignment, gtos_TaskAssignment, "gtos_task", TopicKind::kTask)
GTOS_DDS_TOPIC(TaskResult, gtos_TaskResult, "gtos_result", TopicKind::kResult)
GTOS_DDS_TOPIC(JobProgress, gtos_JobProgress, "gtos_progress", TopicKind::kProgress)
GTOS_DDS_TOPIC(Model, gtos_Model, "gtos_model", TopicKind::kModel)
#undef GTOS_DDS_TOPIC

}  // namespace gtos::dds
