#include "common/jobs/runtime.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <exception>
#include <map>
#include <mutex>
#include <thread>

#include "common/core/error.h"
#include "common/io/json_file.h"
#include "common/io/bytes.h"

namespace gtos::jobs {

// ---- kinds ----

namespace {
std::mutex& RegistryMutex() {
  static std::mutex m;
  return m;
}
std::map<std::string, TaskKind>& Registry() {
  static std::map<std::string, TaskKind> r;
  return r;
}
}  // namespace

void RegisterTaskKind(TaskKind kind) {
  if (kind.name.empty() || !kind.make_context || !kind.check_result || (kind.role != "worker" && kind.role != "trainer")) {
    throw Error("task kind '" + kind.name + "': a kind needs a name, a role (worker or trainer), a context factory "
                "and a result check");
  }
  std::lock_guard<std::mutex> lock(RegistryMutex());
  const std::string name = kind.name;
  Registry()[name] = std::move(kind);
}

bool IsKnownTaskKind(const std::string& name) {
  std::lock_guard<std::mutex> lock(RegistryMutex());
  return Registry().count(name) != 0;
}

TaskKind FindTaskKind(const std::string& name) {
  std::lock_guard<std::mutex> lock(RegistryMutex());
  const auto it = Registry().find(name);
  if (it == Registry().end()) {
    std::string known;
    for (const auto& [k, v] : Registry()) known += (known.empty() ? "" : ", ") + k;
    throw Error("unknown task kind '" + name.substr(0, 100) + "' (this program knows: " +
                (known.empty() ? std::string("none") : known) + ")");
  }
  return it->second;
}

std::string RoleOf(const std::string& kind) { return FindTaskKind(kind).role; }

std::unique_ptr<JobContext> MakeJobContext(const std::string& kind, const std::string& spec, const AssetLocator& assets,
                                           const JobEnvironment& env) {
  const TaskKind k = FindTaskKind(kind);
  // A spec from the bus is parsed as a file is before any kind sees it: one JSON value, no key
  // twice, nested at most 64 deep (100,000 brackets are refused, not recursed into).
  io::ParseJsonStrict(spec, "the " + kind + " job's spec");
  return k.make_context(spec, assets, env);
}

void CheckResult(const std::string& kind, std::string_view result) { FindTaskKind(kind).check_result(result); }

// ---- execution ----

std::vector<std::string> RunIndexedTasks(JobExecutor* jobs, int workers, const std::filesystem::path& lut_path,
                                         const JobSpec& job, int n, const std::string& stage_metrics,
                                         const std::string& label, const std::string& unit, bool progress) {
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<std::string> payloads;
  payloads.reserve(static_cast<std::size_t>(std::max(n, 0)));
  for (int t = 0; t < n; ++t) payloads.push_back(EncodeTaskIndex(static_cast<std::uint32_t>(t)));
  LocalJobExecutor local(std::max(1, workers), JobEnvironment{lut_path});
  JobExecutor* executor = jobs != nullptr ? jobs : &local;
  executor->SetStageMetrics(stage_metrics);
  try {
    return executor->Run(job, payloads, [&](int d, int total) {
      // Nothing to say before the first task is back (no rate, no ETA yet).
      if (!progress || d == 0 || (d != total && d % std::max(1, total / 40) != 0)) return;
      const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const double rate = d / std::max(el, 1e-9);
      std::fprintf(stderr, "%s: %d/%d %s  %.2f %s/s  ETA %.0f s\n", label.c_str(), d, total, unit.c_str(), rate,
                   unit.c_str(), (total - d) / std::max(rate, 1e-9));
    });
  } catch (const std::exception& ex) {
    throw Error(label + ": " + ex.what());
  }
}

void ParallelFor(int threads, int count, const std::function<void(int thread, int i)>& work, const ProgressFn& progress) {
  if (threads < 1 || threads > 1024) throw Error("threads must be in [1, 1024], got " + std::to_string(threads));
  std::vector<std::exception_ptr> errors(static_cast<std::size_t>(std::max(count, 0)));
  std::atomic<int> next{0};
  std::atomic<bool> stop{false};
  std::mutex mu;
  std::condition_variable cv;
  int done = 0;
  auto loop = [&](int thread) {
    for (;;) {
      const int i = next.fetch_add(1);
      if (i >= count || stop) return;
      try {
        work(thread, i);
      } catch (...) {
        errors[static_cast<std::size_t>(i)] = std::current_exception();
        stop = true;  // no point in finishing the batch: it fails
      }
      {
        std::lock_guard<std::mutex> lock(mu);
        ++done;
      }
      cv.notify_one();
    }
  };
  const int n = std::min(threads, std::max(count, 1));
  std::vector<std::thread> pool;
  for (int t = 0; t < n; ++t) pool.emplace_back(loop, t);
  {
    std::unique_lock<std::mutex> lock(mu);
    int reported = -1;
    while (done < count && !stop) {
      cv.wait_for(lock, std::chrono::milliseconds(500));
      if (progress && done != reported) {
        reported = done;
        const int d = done;
        lock.unlock();
        progress(d, count);
        lock.lock();
      }
    }
  }
  for (auto& t : pool) t.join();
  for (const auto& e : errors) {
    if (e) std::rethrow_exception(e);
  }
  if (progress) progress(count, count);
}

LocalJobExecutor::LocalJobExecutor(int threads, JobEnvironment env) : threads_(threads), env_(std::move(env)) {
  if (threads < 1 || threads > 1024) throw Error("executor: threads must be in [1, 1024], got " + std::to_string(threads));
}

std::vector<std::string> LocalJobExecutor::Run(const JobSpec& job, const std::vector<std::string>& payloads,
                                               const ProgressFn& progress) {
  std::string key = job.kind + "\n" + job.spec;
  for (const AssetFile& a : job.assets) key += "\n" + a.name + "=" + a.sha256;
  if (!context_ || key != context_key_) {
    context_.reset();
    context_ = MakeJobContext(job.kind, job.spec, AssetLocator(job.assets), env_);
    context_key_ = std::move(key);
  }
  const JobContext* ctx = context_.get();
  const int n = std::min(threads_, std::max(1, static_cast<int>(payloads.size())));
  std::vector<std::unique_ptr<TaskRunner>> runners(static_cast<std::size_t>(n));
  std::vector<std::string> results(payloads.size());
  ParallelFor(
      n, static_cast<int>(payloads.size()),
      [&](int thread, int i) {
        auto& r = runners[static_cast<std::size_t>(thread)];
        if (!r) r = ctx->NewRunner();
        try {
          results[static_cast<std::size_t>(i)] = r->Run(payloads[static_cast<std::size_t>(i)]);
        } catch (const std::exception& e) {
          throw Error(job.job_id + " task " + std::to_string(i) + ": " + e.what());
        }
      },
      progress);
  return results;
}

// ---- the task index ----

namespace {
constexpr std::uint32_t kIndexTag = 0x49445831;  // "IDX1"
}  // namespace

std::string EncodeTaskIndex(std::uint32_t index) {
  io::ByteWriter w;
  w.Put(kIndexTag);
  w.Put<std::uint32_t>(index);
  return w.Take();
}

std::uint32_t DecodeTaskIndex(std::string_view bytes) {
  io::ByteReader r(bytes, "task index");
  if (r.Get<std::uint32_t>() != kIndexTag) throw Error("task index: wrong record type or format version");
  const auto i = r.Get<std::uint32_t>();
  r.ExpectEnd();
  return i;
}


}  // namespace gtos::jobs
