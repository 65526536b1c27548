#include "common/nn/slice_workers.h"

#include "common/core/error.h"

namespace gtos::nn {

SliceWorkers::SliceWorkers(int threads) : threads_(threads) {
  GTOS_CHECK(threads >= 1, "at least one thread");
  for (int t = 1; t < threads; ++t) pool_.emplace_back([this, t] { Loop(t); });
}

SliceWorkers::~SliceWorkers() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stop_ = true;
  }
  start_cv_.notify_all();
  for (auto& th : pool_) th.join();
}

void SliceWorkers::RunShare(int thread) {
  try {
    for (int s = thread; s < slices_; s += threads_) fn_(ctx_, s);
  } catch (...) {
    std::lock_guard<std::mutex> lock(mu_);
    if (!error_) error_ = std::current_exception();
  }
}

void SliceWorkers::Loop(int thread) {
  std::uint64_t seen = 0;
  for (;;) {
    {
      std::unique_lock<std::mutex> lock(mu_);
      start_cv_.wait(lock, [&] { return stop_ || generation_ != seen; });
      if (stop_) return;
      seen = generation_;
    }
    RunShare(thread);
    {
      std::lock_guard<std::mutex> lock(mu_);
      if (--pending_ == 0) done_cv_.notify_one();
    }
  }
}

void SliceWorkers::Dispatch(int slices, Fn fn, void* ctx) {
  if (threads_ == 1 || slices <= 1) {
    for (int s = 0; s < slices; ++s) fn(ctx, s);
    return;
  }
  {
    std::lock_guard<std::mutex> lock(mu_);
    fn_ = fn;
    ctx_ = ctx;
    slices_ = slices;
    pending_ = threads_ - 1;
    error_ = nullptr;
    ++generation_;
  }
  start_cv_.notify_all();
  RunShare(0);
  std::exception_ptr error;
  {
    std::unique_lock<std::mutex> lock(mu_);
    done_cv_.wait(lock, [&] { return pending_ == 0; });
    error = error_;
  }
  if (error) std::rethrow_exception(error);
}

}  // namespace gtos::nn
