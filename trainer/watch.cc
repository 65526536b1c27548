#include "trainer/watch.h"

#include <cstdio>
#include <map>
#include <memory>

#include "common/dds/model_topic.h"
#include "coordinator/train_stage.h"
#include "trainer/run.h"
#include "worker/worker_loop.h"

namespace gtos::trainer {

int RunWatch(const WatchOptions& options) {
  worker::WorkerOptions o;
  o.id = options.id;
  o.role = "trainer";
  o.threads = 1;  // one training at a time; its threads come from the job (the model does not depend on them)
  o.cache_dir = options.cache_dir;
  o.log = options.log;
  auto publishers = std::make_shared<std::map<std::string, std::unique_ptr<dds::ModelPublisher>>>();
  const std::string name = options.model_name;
  o.on_result = [publishers, name, log = options.log](dds::Participant& p, const dds::JobAnnouncement& job,
                                                      const std::string& payload) {
    if (job.kind != coord::kKindTrain) return;
    std::string blob, sidecar;
    for (const auto& [file, bytes] : coord::DecodeBundle(payload)) {
      if (file == std::string("model/") + kModelFile) blob = bytes;
      if (file == std::string("model/") + kModelSidecar) sidecar = bytes;
    }
    if (blob.empty()) throw Error("the train result of " + job.job_id + " holds no model file");
    auto& pub = (*publishers)[job.run_id];
    if (!pub) pub = std::make_unique<dds::ModelPublisher>(&p, job.run_id);
    const dds::Model m = pub->Publish(name, blob, sidecar);
    if (log) {
      std::fprintf(stderr, "gtos-trainer: published model '%s' version %llu of run %s (%zu bytes, SHA-256 %s)\n",
                   m.name.c_str(), static_cast<unsigned long long>(m.version), m.run_id.c_str(), m.blob.size(),
                   m.sha256.substr(0, 16).c_str());
    }
  };
  return worker::RunWorker(o, worker::InstallStopSignals());
}

}  // namespace gtos::trainer
