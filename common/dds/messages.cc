#include "common/dds/messages.h"

namespace gtos::dds {
namespace {

std::string S(const char* c) { return c != nullptr ? std::string(c) : std::string(); }
char* P(const std::string& s) { return const_cast<char*>(s.c_str()); }
std::string Bytes(const dds_sequence_octet& q) {
  return q._buffer != nullptr ? std::string(reinterpret_cast<const char*>(q._buffer), q._length) : std::string();
}
dds_sequence_octet Octets(const std::string& s) {
  dds_sequence_octet q{};
  q._length = q._maximum = static_cast<std::uint32_t>(s.size());
  q._buffer = reinterpret_cast<std::uint8_t*>(const_cast<char*>(s.data()));
  q._release = false;
  return q;
}

}  // namespace

WorkerStatus Topic<WorkerStatus>::FromC(const C& c) {
  return WorkerStatus{S(c.worker_id), c.protocol_version, S(c.software_version), S(c.host), c.cores, c.busy,
                      c.tasks_done, S(c.role)};
}
void Topic<WorkerStatus>::WithC(const WorkerStatus& m, const std::function<void(const C&)>& fn) {
  const C c{P(m.worker_id), m.protocol_version, P(m.software_version), P(m.host), m.cores, m.busy, m.tasks_done, P(m.role)};
  fn(c);
}

JobAnnouncement Topic<JobAnnouncement>::FromC(const C& c) {
  JobAnnouncement m{S(c.job_id), c.protocol_version, S(c.run_id), S(c.kind), S(c.spec), {}, c.num_tasks, c.active};
  for (std::uint32_t i = 0; i < c.assets._length && c.assets._buffer != nullptr; ++i) {
    m.assets.push_back({S(c.assets._buffer[i].name), S(c.assets._buffer[i].sha256)});
  }
  return m;
}
void Topic<JobAnnouncement>::WithC(const JobAnnouncement& m, const std::function<void(const C&)>& fn) {
  std::vector<gtos_AssetRef> refs;
  refs.reserve(m.assets.size());
  for (const AssetRef& a : m.assets) refs.push_back({P(a.name), P(a.sha256)});
  dds_sequence_gtos_AssetRef seq{};
  seq._length = seq._maximum = static_cast<std::uint32_t>(refs.size());
  seq._buffer = refs.data();
  seq._release = false;
  const C c{P(m.job_id), m.protocol_version, P(m.run_id), P(m.kind), P(m.spec), seq, m.num_tasks, m.active};
  fn(c);
}

Asset Topic<Asset>::FromC(const C& c) { return Asset{S(c.asset_id), c.protocol_version, Bytes(c.data)}; }
void Topic<Asset>::WithC(const Asset& m, const std::function<void(const C&)>& fn) {
  const C c{P(m.asset_id), m.protocol_version, Octets(m.data)};
  fn(c);
}

TaskAssignment Topic<TaskAssignment>::FromC(const C& c) {
  return TaskAssignment{c.protocol_version, S(c.job_id), c.task_id, c.attempt, S(c.worker_id), Bytes(c.payload)};
}
void Topic<TaskAssignment>::WithC(const TaskAssignment& m, const std::function<void(const C&)>& fn) {
  const C c{m.protocol_version, P(m.job_id), m.task_id, m.attempt, P(m.worker_id), Octets(m.payload)};
  fn(c);
}

TaskResult Topic<TaskResult>::FromC(const C& c) {
  return TaskResult{c.protocol_version, S(c.job_id), c.task_id,       c.attempt,   S(c.worker_id),
                    c.status == gtos_TASK_OK, S(c.error),   Bytes(c.payload), S(c.sha256), c.compute_s};
}
void Topic<TaskResult>::WithC(const TaskResult& m, const std::function<void(const C&)>& fn) {
  const C c{m.protocol_version, P(m.job_id), m.task_id, m.attempt, P(m.worker_id),
            m.ok ? gtos_TASK_OK : gtos_TASK_FAILED, P(m.error), Octets(m.payload), P(m.sha256), m.compute_s};
  fn(c);
}

JobProgress Topic<JobProgress>::FromC(const C& c) {
  return JobProgress{S(c.job_id), c.protocol_version, S(c.run_id), S(c.stage), c.done, c.total, c.rate, c.eta_s,
                     S(c.state), S(c.metrics)};
}
void Topic<JobProgress>::WithC(const JobProgress& m, const std::function<void(const C&)>& fn) {
  const C c{P(m.job_id), m.protocol_version, P(m.run_id), P(m.stage), m.done, m.total, m.rate, m.eta_s,
            P(m.state), P(m.metrics)};
  fn(c);
}

Model Topic<Model>::FromC(const C& c) {
  return Model{S(c.name), c.protocol_version, c.version, S(c.run_id), S(c.metrics), Bytes(c.blob), S(c.sha256)};
}
void Topic<Model>::WithC(const Model& m, const std::function<void(const C&)>& fn) {
  const C c{P(m.name), m.protocol_version, m.version, P(m.run_id), P(m.metrics), Octets(m.blob), P(m.sha256)};
  fn(c);
}

}  // namespace gtos::dds
