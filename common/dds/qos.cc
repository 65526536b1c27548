#include "common/dds/qos.h"

namespace gtos::dds {

Qos TopicQos(TopicKind kind) {
  Qos q(dds_create_qos());
  dds_qset_reliability(q.get(), DDS_RELIABILITY_RELIABLE, DDS_SECS(10));
  switch (kind) {
    case TopicKind::kWorkerStatus:
      dds_qset_history(q.get(), DDS_HISTORY_KEEP_LAST, 1);
      dds_qset_durability(q.get(), DDS_DURABILITY_VOLATILE);
      dds_qset_liveliness(q.get(), DDS_LIVELINESS_AUTOMATIC, DDS_MSECS(static_cast<int>(kWorkerLivelinessLeaseS * 1000)));
      dds_qset_writer_data_lifecycle(q.get(), true);
      break;
    case TopicKind::kJob:
    case TopicKind::kAsset:
    case TopicKind::kProgress:
    case TopicKind::kModel:
      dds_qset_history(q.get(), DDS_HISTORY_KEEP_LAST, 1);
      dds_qset_durability(q.get(), DDS_DURABILITY_TRANSIENT_LOCAL);
      dds_qset_durability_service(q.get(), 0, DDS_HISTORY_KEEP_LAST, 1, DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED,
                                  DDS_LENGTH_UNLIMITED);
      break;
    case TopicKind::kTask:
    case TopicKind::kResult:
      dds_qset_history(q.get(), DDS_HISTORY_KEEP_ALL, 0);
      dds_qset_durability(q.get(), DDS_DURABILITY_VOLATILE);
      dds_qset_resource_limits(q.get(), DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED);
      break;
  }
  return q;
}

Qos PartitionQos(const std::string& partition) {
  Qos q(dds_create_qos());
  dds_qset_partition1(q.get(), partition.c_str());
  return q;
}

std::string RunPartition(const std::string& run_id) { return "gtos.run." + run_id; }

std::string WhyNotRunId(const std::string& run_id) {
  if (run_id.empty()) return "is empty";
  if (run_id.size() > 64) return "is longer than 64 characters";
  for (const char c : run_id) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' || c == '-' ||
                    c == '_';
    if (!ok) return "may hold only letters, digits, '.', '-' and '_'";
  }
  return "";
}

}  // namespace gtos::dds
