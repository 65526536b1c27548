// The task runtime every role shares: a registry of task kinds (each kind declares the role that
// runs it, how to build a job's constant model on a worker, and how to check a result), the
// JobExecutor interface with its in-process implementation, and the task-index codec.
//
// A process knows the kinds it registered: a worker registers the worker kinds
// (tasks::RegisterWorkerTasks), the trainer the trainer kinds, the coordinator all of them (it
// runs jobs in process and checks every result it is sent). A job's constant model (track, line,
// spiral table, population, ...) is built once per process by the kind's factory; each thread
// runs tasks through its own TaskRunner (mutable scratch).
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "common/jobs/job.h"

namespace gtos::jobs {

// Called from the calling thread with (tasks done, total) while a batch runs, and once at the end.
using ProgressFn = std::function<void(int done, int total)>;

class TaskRunner {
 public:
  virtual ~TaskRunner() = default;
  virtual std::string Run(std::string_view payload) = 0;
};

class JobContext {
 public:
  virtual ~JobContext() = default;
  virtual std::unique_ptr<TaskRunner> NewRunner() const = 0;
};

struct JobEnvironment {
  std::filesystem::path lut_path;   // spiral table; empty: SpiralLut::DefaultPath()
  bool progress = true;             // long tasks (training) may print progress on stderr
};

using JobContextFactory = std::function<std::unique_ptr<JobContext>(const std::string& spec, const AssetLocator& assets,
                                                                    const JobEnvironment& env)>;

// A model that a result carries, for the trainer to publish on the bus (common/dds/model_topic.h).
struct PublishedModel {
  std::string name;  // empty: the trainer's --model-name
  std::string blob, sidecar;
};

struct TaskKind {
  std::string name;                  // "synthesize.eval", "enumerate.subtree", "race.h2h", "train", ...
  std::string role = "worker";       // who takes its tasks: "worker" or "trainer"
  JobContextFactory make_context;    // the worker side: a job's constant model
  // Throws gtos::Error when a result payload is not a well-formed result of this kind (the
  // coordinator checks every result it receives, and every one it resumes from its store).
  std::function<void(std::string_view result)> check_result;
  // The models a trainer publishes from a result of this kind (empty: the kind publishes none).
  // Throws gtos::Error when the result lacks one it must carry.
  std::function<std::vector<PublishedModel>(std::string_view result)> published_models;
};

// Adds a kind (or replaces the one of that name). Thread-safe.
void RegisterTaskKind(TaskKind kind);
bool IsKnownTaskKind(const std::string& name);
// Throws gtos::Error "unknown task kind 'x' (this program knows: a, b)".
TaskKind FindTaskKind(const std::string& name);
// The role of a kind's tasks ("worker" or "trainer"); throws for an unknown kind.
std::string RoleOf(const std::string& kind);
// Throws gtos::Error for an unknown kind or a spec the kind cannot use.
std::unique_ptr<JobContext> MakeJobContext(const std::string& kind, const std::string& spec, const AssetLocator& assets,
                                           const JobEnvironment& env);
// Throws gtos::Error when `result` is not a well-formed result of `kind`.
void CheckResult(const std::string& kind, std::string_view result);

class JobExecutor {
 public:
  virtual ~JobExecutor() = default;
  // results[i] = the result of payloads[i]. Throws gtos::Error naming the task if one failed.
  virtual std::vector<std::string> Run(const JobSpec& job, const std::vector<std::string>& payloads,
                                       const ProgressFn& progress) = 0;
  // Per-stage figures (a JSON object's text) that the executor reports with the progress of the
  // next jobs (the DDS executor publishes them on gtos_progress; the local one ignores them).
  virtual void SetStageMetrics(const std::string& /*metrics_json*/) {}
};

// Threads in this process, the assets read where they are. The constant model of the last job
// is kept for the next job of the same kind, spec and assets (every CMA-ES generation), as a
// worker keeps it.
class LocalJobExecutor : public JobExecutor {
 public:
  LocalJobExecutor(int threads, JobEnvironment env);
  std::vector<std::string> Run(const JobSpec& job, const std::vector<std::string>& payloads,
                               const ProgressFn& progress) override;

 private:
  int threads_;
  JobEnvironment env_;
  std::string context_key_;
  std::unique_ptr<JobContext> context_;
};

// Runs work(thread, i) for every i in [0, count) exactly once on `threads` threads (thread in
// [0, threads)); the first error by index is rethrown at the end. progress(done, total) is
// called from the calling thread.
void ParallelFor(int threads, int count, const std::function<void(int thread, int i)>& work, const ProgressFn& progress);

// Runs tasks 0..n-1 of `job` (payload EncodeTaskIndex(i)) on `jobs`, or on `workers` threads in
// this process when it is null; publishes `stage_metrics` (JSON text); with `progress`, prints
// "<label>: d/n <unit>  r <unit>/s  ETA" lines about 40 times. Errors are rethrown prefixed by
// "<label>: ". Returns the results in task order.
std::vector<std::string> RunIndexedTasks(JobExecutor* jobs, int workers, const std::filesystem::path& lut_path,
                                         const JobSpec& job, int n, const std::string& stage_metrics,
                                         const std::string& label, const std::string& unit, bool progress);

// The payload of an indexed task (exact, tagged: a truncated or padded payload is an error).
std::string EncodeTaskIndex(std::uint32_t index);
std::uint32_t DecodeTaskIndex(std::string_view bytes);

}  // namespace gtos::jobs
