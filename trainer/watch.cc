#include "trainer/watch.h"

#include <cstdio>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "common/dds/model_topic.h"
#include "common/dds/task_server.h"
#include "common/jobs/runtime.h"
#include "common/tasks/register.h"

namespace gtos::trainer {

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
  // Every result whose kind carries models (jobs::TaskKind::published_models): each published on
  // the bus under its name (the regret model under --model-name).
  o.on_result = [publishers, name, log = options.log](dds::Participant& p, const dds::JobAnnouncement& job,
                                                      const std::string& payload) {
    const jobs::TaskKind kind = jobs::FindTaskKind(job.kind);
    if (!kind.published_models) return;
    std::vector<jobs::PublishedModel> models;
    try {
      models = kind.published_models(payload);
    } catch (const Error& e) {
      throw Error("the " + job.kind + " result of " + job.job_id + " " + e.what());
    }
    auto& pub = (*publishers)[job.run_id];
    if (!pub) pub = std::make_unique<dds::ModelPublisher>(&p, job.run_id);
    for (const jobs::PublishedModel& model : models) {
      const dds::Model m = pub->Publish(model.name.empty() ? name : model.name, model.blob, model.sidecar);
      if (log) {
        std::fprintf(stderr, "gtos-trainer: published model '%s' version %llu of run %s (%zu bytes, SHA-256 %s)\n",
                     m.name.c_str(), static_cast<unsigned long long>(m.version), m.run_id.c_str(), m.blob.size(),
                     m.sha256.substr(0, 16).c_str());
      }
    }
  };
  tasks::RegisterTrainerTasks();  // every linked task kind of role "trainer"
  return dds::ServeTasks(o, dds::InstallStopSignals());
}

}  // namespace gtos::trainer
