// A fixed set of threads that run the slices of a batch: Run(slices, body) calls body(s) for
// every s in [0, slices), slice s on thread s % threads (thread 0 is the caller), and returns
// when all are done. The threads are started once and wait on a condition variable between
// runs, so a run allocates nothing (a body that throws: the first exception is rethrown).
// Which thread runs a slice never changes a result: each slice writes only its own buffers
// and the caller combines them in slice order.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace gtos::nn {

class SliceWorkers {
 public:
  explicit SliceWorkers(int threads);
  ~SliceWorkers();
  SliceWorkers(const SliceWorkers&) = delete;
  SliceWorkers& operator=(const SliceWorkers&) = delete;

  int threads() const { return threads_; }

  template <class F>
  void Run(int slices, F& body) {
    Dispatch(slices, &Trampoline<F>, &body);
  }

 private:
  using Fn = void (*)(void*, int);
  template <class F>
  static void Trampoline(void* ctx, int slice) {
    (*static_cast<F*>(ctx))(slice);
  }
  void Dispatch(int slices, Fn fn, void* ctx);
  void RunShare(int thread);
  void Loop(int thread);

  int threads_;
  std::vector<std::thread> pool_;
  std::mutex mu_;
  std::condition_variable start_cv_, done_cv_;
  std::uint64_t generation_ = 0;
  int pending_ = 0;
  bool stop_ = false;
  Fn fn_ = nullptr;
  void* ctx_ = nullptr;
  int slices_ = 0;
  std::exception_ptr error_;
};

}  // namespace gtos::nn
