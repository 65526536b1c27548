#include "common/dds/model_topic.h"

#include <chrono>
#include <cstdio>

#include "common/io/safe_path.h"
#include "common/io/sha256.h"

namespace gtos::dds {

ModelPublisher::ModelPublisher(Participant* p, const std::string& run_id) : run_id_(run_id), writer_(*p, RunPartition(run_id)) {}

Model ModelPublisher::Publish(const std::string& name, const std::string& blob, const std::string& metrics_json) {
  Model m;
  m.name = name;
  m.version = static_cast<std::uint64_t>(
      std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::system_clock::now().time_since_epoch()).count());
  m.run_id = run_id_;
  m.metrics = metrics_json;
  m.blob = blob;
  m.sha256 = io::Sha256Hex(blob);
  writer_.Write(m);
  return m;
}

Model PullModel(Participant* p, const std::string& name, const std::string& run_id, double timeout_s, double settle_s,
                const ModelCheck& check) {
  Reader<Model> reader(*p, run_id.empty() ? std::string(kAllRunsPartition) : RunPartition(run_id));
  WaitSet ws(*p);
  ws.Attach(reader.get());
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  bool have = false;
  Model best;
  std::string bad;
  Clock::time_point deadline = t0 + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(timeout_s));
  while (Clock::now() < deadline) {
    ws.Wait(0.1);
    for (auto& s : reader.Take()) {
      if (!s.valid || s.data.name != name) continue;
      const std::string which = "version " + std::to_string(s.data.version) + " of run '" + io::PrintableName(s.data.run_id) + "'";
      if (s.data.protocol_version != kProtocolVersion) {
        bad = which + " is of protocol " + std::to_string(s.data.protocol_version);
        continue;
      }
      if (io::Sha256Hex(s.data.blob) != s.data.sha256) {
        bad = which + " does not match its SHA-256";
        continue;
      }
      if (check) {
        const std::string why = check(s.data);
        if (!why.empty()) {
          bad = which + ": " + why;
          continue;
        }
      }
      if (have && s.data.version <= best.version) continue;
      best = std::move(s.data);
      if (!have) {
        deadline = std::min(deadline, Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                                         std::chrono::duration<double>(settle_s)));
      }
      have = true;
    }
  }
  if (!have) {
    const std::string partition = run_id.empty() ? std::string(kAllRunsPartition) : RunPartition(run_id);
    char within[64];
    std::snprintf(within, sizeof within, "%g", timeout_s);
    throw Error("no model named '" + io::PrintableName(name) + "' on the bus within " + within + " s" +
                (bad.empty() ? std::string(" (is a gtos-trainer --watch running with the same CYCLONEDDS_URI and GTOS_DDS_DOMAIN?)")
                             : " passed the checks (refused: " + bad + ")") +
                "; listened on " + p->Listening(partition));
  }
  return best;
}

}  // namespace gtos::dds
