#include "coordinator/executor.h"

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <exception>
#include <mutex>
#include <thread>

#include "common/core/error.h"

namespace gtos::coord {

ThreadPoolExecutor::ThreadPoolExecutor(const EvalContext& context, int workers) {
  if (workers < 1 || workers > 1024) throw Error("executor: workers must be in [1, 1024], got " + std::to_string(workers));
  for (int i = 0; i < workers; ++i) evaluators_.push_back(std::make_unique<Evaluator>(context));
}

std::vector<EvalResult> ThreadPoolExecutor::Run(std::span<const EvalTask> tasks, const ProgressFn& progress) {
  const int total = static_cast<int>(tasks.size());
  std::vector<EvalResult> results(tasks.size());
  std::vector<std::exception_ptr> errors(tasks.size());
  std::atomic<int> next{0};
  std::mutex mu;
  std::condition_variable cv;
  int done = 0;
  auto work = [&](Evaluator* ev) {
    for (;;) {
      const int i = next.fetch_add(1);
      if (i >= total) return;
      try {
        results[static_cast<std::size_t>(i)] = ev->Evaluate(tasks[static_cast<std::size_t>(i)]);
      } catch (...) {
        errors[static_cast<std::size_t>(i)] = std::current_exception();
      }
      {
        std::lock_guard<std::mutex> lock(mu);
        ++done;
      }
      cv.notify_one();
    }
  };
  std::vector<std::thread> threads;
  const int n = std::min(workers(), std::max(total, 1));
  threads.reserve(static_cast<std::size_t>(n));
  for (int w = 0; w < n; ++w) threads.emplace_back(work, evaluators_[static_cast<std::size_t>(w)].get());
  {
    std::unique_lock<std::mutex> lock(mu);
    int reported = -1;
    while (done < total) {
      cv.wait_for(lock, std::chrono::milliseconds(500));
      if (progress && done != reported) {
        reported = done;
        const int d = done;
        lock.unlock();
        progress(d, total);
        lock.lock();
      }
    }
  }
  for (std::thread& t : threads) t.join();
  if (progress) progress(total, total);
  for (const std::exception_ptr& e : errors) {
    if (e) std::rethrow_exception(e);
  }
  return results;
}

}  // namespace gtos::coord
