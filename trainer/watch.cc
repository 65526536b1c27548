#include "trainer/watch.h"

#include <cstdio>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "common/dds/model_topic.h"
#include "common/dds/task_server.h"
#include "common/regret/fit.h"
#include "common/tasks/ppo_task.h"
#include "common/tasks/train_task.h"

namespace gtos::trainer {
namespace {
constexpr const char* kRacerName = "racer";
}  // namespace

int RunWatch(const WatchOptions& options) {
  dds::TaskServerOptions o;
  o.id = options.id;
  o.role = "trainer";
  o.threads = 1;  // one training at a time; its threads come from the job (the model does not depend on them)
  o.cache_dir = options.cache_dir;
  o.log = options.log;
  o.run_id = options.run_id;
  o.fault = options.fault;
  auto publishers = std::make_shared<std::map<std::string, std::unique_ptr<dds::ModelPublisher>>>();
  const std::string name = options.model_name;
  o.on_result = [publishers, name, log = options.log](dds::Participant& p, const dds::JobAnnouncement& job,
                                                      const std::string& payload) {
    if (job.kind != tasks::kKindTrain) return;
    std::string blob, sidecar, racer;
    for (const auto& [file, bytes] : tasks::DecodeBundle(payload)) {
      if (file == std::string("model/") + regret::kModelFile) blob = bytes;
      if (file == std::string("model/") + regret::kModelSidecar) sidecar = bytes;
      if (file == std::string("model/") + tasks::kRacerFile) racer = bytes;
    }
    if (blob.empty()) throw Error("the train result of " + job.job_id + " holds no model file");
    auto& pub = (*publishers)[job.run_id];
    if (!pub) pub = std::make_unique<dds::ModelPublisher>(&p, job.run_id);
    // The regret model under --model-name, and the racer bundle (model + population + Objective
    // Space: what `gtos race --pull racer` races) under "racer".
    std::vector<std::pair<std::string, const std::string*>> out = {{name, &blob}};
    if (!racer.empty()) out.emplace_back(kRacerName, &racer);
    for (const auto& [n, bytes] : out) {
      const dds::Model m = pub->Publish(n, *bytes, sidecar);
      if (log) {
        std::fprintf(stderr, "gtos-trainer: published model '%s' version %llu of run %s (%zu bytes, SHA-256 %s)\n",
                     m.name.c_str(), static_cast<unsigned long long>(m.version), m.run_id.c_str(), m.blob.size(),
                     m.sha256.substr(0, 16).c_str());
      }
    }
  };
  tasks::RegisterTrainTask();
  tasks::RegisterPpoTask();  // Table 1's PPO policies (issue 15)
  return dds::ServeTasks(o, dds::InstallStopSignals());
}

}  // namespace gtos::trainer
