// Executors run a batch of EvalTasks (one optimizer generation) and return the results in task
// order. The in-process thread pool is the default; JobBackedExecutor (jobs.h) runs them as a
// job on any JobExecutor — the DDS executor leases them to workers and collects results by index.
// Since a result is a pure function of its task, any executor gives bitwise-identical results.
#pragma once

#include <functional>
#include <memory>
#include <span>
#include <vector>

#include "coordinator/evaluation.h"

namespace gtos::coord {

// Called from the calling thread with (tasks done, total) while a batch runs, and once at the end.
using ProgressFn = std::function<void(int done, int total)>;

class Executor {
 public:
  virtual ~Executor() = default;
  // results[i] = Evaluate(tasks[i]). Throws the first task's gtos::Error (by task index) if any
  // task failed.
  virtual std::vector<EvalResult> Run(std::span<const EvalTask> tasks, const ProgressFn& progress) = 0;
};

// `workers` threads (>= 1), each with its own Evaluator (Race), pulling tasks from a shared
// counter. Threads live for one Run call.
class ThreadPoolExecutor : public Executor {
 public:
  ThreadPoolExecutor(const EvalContext& context, int workers);
  std::vector<EvalResult> Run(std::span<const EvalTask> tasks, const ProgressFn& progress) override;
  int workers() const { return static_cast<int>(evaluators_.size()); }

 private:
  std::vector<std::unique_ptr<Evaluator>> evaluators_;
};

}  // namespace gtos::coord
