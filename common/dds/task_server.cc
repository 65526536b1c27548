#include "common/dds/task_server.h"

#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>
#include <vector>

#include "common/core/error.h"
#include "common/dds/dds.h"
#include "common/io/atomic_file.h"
#include "common/io/safe_path.h"
#include "common/io/sha256.h"
#include "common/jobs/runtime.h"

namespace gtos::dds {
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

constexpr std::size_t kMaxJobAssets = 4096;
// Tasks whose job has not been announced are held this long, then dropped (a peer that assigns
// tasks of jobs it never announces cannot fill this worker's memory).
constexpr double kOrphanTaskS = 120.0;
constexpr std::size_t kMaxWaitingTasks = 100000;

std::atomic<bool> g_stop{false};
void OnSignal(int) { g_stop = true; }

std::string HostName() {
  char buf[256] = {0};
  if (gethostname(buf, sizeof buf - 1) != 0) return "unknown";
  return buf;
}

fs::path DefaultCacheDir() {
  if (const char* c = std::getenv("GTOS_CACHE_DIR"); c != nullptr && *c != '\0') return fs::path(c) / "worker";
  if (const char* h = std::getenv("HOME"); h != nullptr && *h != '\0') return fs::path(h) / ".cache" / "gtos" / "worker";
  return fs::temp_directory_path() / "gtos-worker-cache";
}

// A job as this worker knows it.
struct Job {
  JobAnnouncement ann;
  std::string key;       // SHA-256 of kind, spec and assets: jobs with one key share a context
  bool materialized = false;
  std::string refused;   // why this worker will not run the job ("" = it will)
};

// Why a job announcement from the bus is not safe to materialize, or "". Every asset name
// becomes a path under the job's folder and every id a file name in the asset cache, so both
// are checked here, before anything touches the disk.
std::string WhyRefuseJob(const JobAnnouncement& a) {
  if (const std::string why = WhyNotRunId(a.run_id); !why.empty()) return "its run id " + why;
  if (a.assets.size() > kMaxJobAssets) return "more than " + std::to_string(kMaxJobAssets) + " assets";
  std::set<std::string> names;
  for (const auto& r : a.assets) {
    const std::string why = io::WhyNotConfined(r.name);
    if (!why.empty()) return "asset name '" + io::PrintableName(r.name) + "' " + why;
    if (!io::IsSha256Hex(r.sha256)) return "asset '" + r.name + "' has an id that is not a SHA-256 hex digest";
    if (!names.insert(r.name).second) return "asset name '" + r.name + "' appears twice";
  }
  return "";
}

// A job's constant model, built once by the first thread that needs it.
struct ContextSlot {
  std::once_flag once;
  std::unique_ptr<jobs::JobContext> ctx;
  std::string error;
};

struct Work {
  std::shared_ptr<const Job> job;
  TaskAssignment task;
};

struct Outgoing {
  std::shared_ptr<const Job> job;
  TaskResult result;
};

struct Fault {
  std::string kind;
  long n = 0;
};

Fault ParseFault(const std::string& s) {
  if (s.empty()) return {};
  const auto colon = s.find(':');
  Fault f;
  f.kind = s.substr(0, colon);
  if (colon == std::string::npos || (f.kind != "corrupt" && f.kind != "version" && f.kind != "fail" && f.kind != "die")) {
    throw Error("--fault '" + s + "': expected corrupt:N, version:N, fail:N or die:N");
  }
  f.n = std::strtol(s.c_str() + colon + 1, nullptr, 10);
  if (f.n < 1) throw Error("--fault '" + s + "': N must be >= 1");
  return f;
}

// The partition this server reads jobs, assets and tasks from: one run's, or every run's.
std::string Partition(const std::string& run_id) {
  if (run_id.empty()) return kAllRunsPartition;
  if (const std::string why = WhyNotRunId(run_id); !why.empty()) {
    throw Error("--run-id '" + io::PrintableName(run_id) + "' " + why);
  }
  return RunPartition(run_id);
}

class Worker {
 public:
  Worker(const TaskServerOptions& o, const std::atomic<bool>* stop)
      : o_(o),
        stop_(stop),
        fault_(ParseFault(o.fault)),
        id_(o.id.empty() ? HostName() + "-" + std::to_string(getpid()) : o.id),
        cache_(o.cache_dir.empty() ? DefaultCacheDir() : o.cache_dir),
        job_r_(p_, Partition(o.run_id)),
        asset_r_(p_, Partition(o.run_id)),
        task_r_(p_, Partition(o.run_id)),
        status_w_(p_, kWorkersPartition),
        ws_(p_) {
    if (o.threads < 1 || o.threads > 1024) throw Error("--threads must be in [1, 1024]");
    if (o.role != "worker" && o.role != "trainer") throw Error("role must be worker or trainer");
    fs::create_directories(cache_ / "assets");
    fs::create_directories(cache_ / "jobs");
    ws_.Attach(job_r_.get());
    ws_.Attach(asset_r_.get());
    ws_.Attach(task_r_.get());
  }

  int Run() {
    Log("worker " + id_ + " up: role " + o_.role + ", " + std::to_string(o_.threads) + " threads, build " +
        SoftwareVersion() + ", domain " + p_.domain_label() + ", cache " + cache_.string() +
        (o_.run_id.empty() ? ", every run" : ", run " + o_.run_id + " only") + "; listening on " +
        p_.Listening(Partition(o_.run_id)));
    std::vector<std::thread> threads;
    for (int i = 0; i < o_.threads; ++i) threads.emplace_back([this] { TaskThread(); });
    auto last_status = Clock::now() - std::chrono::seconds(10);
    const auto started = Clock::now();
    while (!stop_->load()) {
      ReadJobs();
      ReadAssets();
      ReadTasks();
      Dispatch();
      Flush();
      const auto now = Clock::now();
      if (std::chrono::duration<double>(now - last_status).count() >= 0.5) {
        PublishStatus();
        last_status = now;
      }
      if (jobs_.empty() && std::chrono::duration<double>(now - started).count() >= 30.0 && warned_.insert("no-job").second) {
        Log("no job announced in 30 s (is a gtos-coordinator --executor dds on the same bus?); listening on " +
            p_.Listening(Partition(o_.run_id)));
      }
      if (o_.max_tasks >= 0 && sent_ >= o_.max_tasks) break;
      ws_.Wait(0.1);
    }
    {
      std::lock_guard<std::mutex> lock(mu_);
      quit_ = true;
      queue_.clear();
    }
    cv_.notify_all();
    for (auto& t : threads) t.join();
    WorkerStatus s = Status();
    status_w_.Dispose(s);
    Log("worker " + id_ + " stopping after " + std::to_string(sent_) + " results");
    return 0;
  }

 private:
  void Log(const std::string& s) const {
    if (o_.log) std::fprintf(stderr, "gtos-%s: %s\n", o_.role.c_str(), s.c_str());
  }

  WorkerStatus Status() {
    WorkerStatus s;
    s.worker_id = id_;
    s.software_version = SoftwareVersion();
    s.host = HostName();
    s.cores = static_cast<std::uint32_t>(o_.threads);
    s.role = o_.role;
    std::lock_guard<std::mutex> lock(mu_);
    s.busy = static_cast<std::uint32_t>(queue_.size() + running_);
    s.tasks_done = static_cast<std::uint64_t>(sent_);
    return s;
  }
  void PublishStatus() { status_w_.Write(Status()); }

  void ReadJobs() {
    for (auto& s : job_r_.Take()) {
      if (!s.valid) continue;
      const JobAnnouncement& a = s.data;
      if (!o_.run_id.empty() && a.run_id != o_.run_id) continue;  // another run's job in our partition
      if (a.protocol_version != kProtocolVersion) {
        if (warned_.insert("job-version " + a.job_id).second) {
          Log("ignoring job " + io::PrintableName(a.job_id) + ": protocol " + std::to_string(a.protocol_version) + " (this worker speaks " +
              std::to_string(kProtocolVersion) + ")");
        }
        continue;
      }
      auto j = std::make_shared<Job>();
      j->ann = a;
      j->refused = WhyRefuseJob(a);
      if (!j->refused.empty()) {
        if (warned_.insert("refused " + a.job_id).second) {
          Log("refusing job " + io::PrintableName(a.job_id) + ": " + j->refused);
        }
      } else {
        for (const auto& r : a.assets) wanted_.insert(r.sha256);
      }
      std::string k = a.kind + "\n" + a.spec;
      for (const auto& r : a.assets) k += "\n" + r.name + "=" + r.sha256;
      j->key = io::Sha256Hex(k);
      const auto old = jobs_.find(a.job_id);
      if (old != jobs_.end()) j->materialized = old->second->materialized && old->second->key == j->key;
      if (a.active && (old == jobs_.end() || !old->second->ann.active)) {
        Log("job " + io::PrintableName(a.job_id) + " (" + io::PrintableName(a.kind) + ", " + std::to_string(a.num_tasks) +
            " tasks)");
      }
      jobs_[a.job_id] = j;
      if (!a.active) {
        std::lock_guard<std::mutex> lock(mu_);
        std::erase_if(queue_, [&](const Work& w) { return w.task.job_id == a.job_id; });
      }
    }
  }

  // Assets are content-addressed: one whose bytes do not hash to its id is dropped, and so is
  // one above the size limit. Only assets that a job this worker accepted refers to are written
  // to the cache; others wait in memory (up to the same limit in all) for their job.
  void ReadAssets() {
    for (auto& s : asset_r_.Take()) {
      if (!s.valid || s.data.protocol_version != kProtocolVersion) continue;
      const std::string& id = s.data.asset_id;
      if (s.data.data.size() > o_.max_asset_bytes) {
        if (warned_.insert("big " + id).second) {
          Log("ignoring asset " + io::PrintableName(id) + ": " + std::to_string(s.data.data.size()) +
              " bytes, more than --max-asset-mib allows");
        }
        continue;
      }
      if (!io::IsSha256Hex(id) || io::Sha256Hex(s.data.data) != id) {
        Log("ignoring asset " + io::PrintableName(id) + ": content does not match its id");
        continue;
      }
      if (wanted_.count(id)) {
        StoreAsset(id, s.data.data);
      } else if (!have_assets_.count(id)) {
        pending_bytes_ += s.data.data.size();
        pending_[id] = std::move(s.data.data);
        pending_order_.push_back(id);
        while (pending_bytes_ > o_.max_asset_bytes && !pending_order_.empty()) {
          const auto it = pending_.find(pending_order_.front());
          if (it != pending_.end()) {
            pending_bytes_ -= it->second.size();
            pending_.erase(it);
          }
          pending_order_.pop_front();
        }
      }
    }
    // Assets that arrived before their job.
    for (auto it = pending_.begin(); it != pending_.end();) {
      if (wanted_.count(it->first)) {
        StoreAsset(it->first, it->second);
        pending_bytes_ -= it->second.size();
        it = pending_.erase(it);
      } else {
        ++it;
      }
    }
  }

  void StoreAsset(const std::string& id, const std::string& data) {
    const fs::path f = cache_ / "assets" / id;  // id: 64 hex digits (checked)
    if (!fs::exists(f)) io::WriteFileAtomic(f, data);
    have_assets_.insert(id);
  }

  bool HasAsset(const std::string& sha) {
    if (have_assets_.count(sha)) return true;
    if (!io::IsSha256Hex(sha)) return false;
    const fs::path f = cache_ / "assets" / sha;
    std::error_code ec;
    if (fs::is_regular_file(f, ec) && io::Sha256File(f) == sha) {
      have_assets_.insert(sha);
      return true;
    }
    return false;
  }

  void ReadTasks() {
    for (auto& s : task_r_.Take()) {
      if (!s.valid || s.data.worker_id != id_) continue;
      if (s.data.protocol_version != kProtocolVersion) {
        Log("ignoring a task of protocol " + std::to_string(s.data.protocol_version));
        continue;
      }
      if (waiting_.size() >= kMaxWaitingTasks) {
        if (warned_.insert("waiting-full").second) Log("dropping tasks: " + std::to_string(kMaxWaitingTasks) + " wait for their job");
        continue;
      }
      waiting_.push_back(Waiting{std::move(s.data), Clock::now()});
    }
  }

  // Moves waiting tasks whose job and assets are here onto the threads' queue.
  void Dispatch() {
    std::vector<Waiting> keep;
    const auto now = Clock::now();
    for (auto& wt : waiting_) {
      TaskAssignment& t = wt.task;
      const auto it = jobs_.find(t.job_id);
      if (it == jobs_.end()) {
        // The announcement is on its way (or never comes: then drop the task after a while).
        if (std::chrono::duration<double>(now - wt.since).count() < kOrphanTaskS) keep.push_back(std::move(wt));
        continue;
      }
      const std::shared_ptr<Job>& job = it->second;
      if (!job->ann.active) continue;  // the job is over: drop
      if (!job->refused.empty()) {  // tell the coordinator why, once per task
        TaskResult r;
        r.job_id = t.job_id;
        r.task_id = t.task_id;
        r.attempt = t.attempt;
        r.worker_id = id_;
        r.ok = false;
        r.error = "worker " + id_ + " refuses job " + io::PrintableName(t.job_id) + ": " + job->refused;
        r.sha256 = io::Sha256Hex(r.payload);
        std::lock_guard<std::mutex> lock(mu_);
        outbox_.push_back(Outgoing{job, std::move(r)});
        continue;
      }
      if (!job->materialized) {
        bool all = true;
        for (const auto& a : job->ann.assets) all = all && HasAsset(a.sha256);
        if (!all) {
          keep.push_back(std::move(wt));
          continue;
        }
        const fs::path dir = cache_ / "jobs" / job->key.substr(0, 16);
        for (const auto& a : job->ann.assets) {
          const fs::path f = io::ConfinedPath(dir, a.name, "job " + job->ann.job_id);  // checked in ReadJobs
          std::error_code ec;
          if (fs::is_regular_file(f, ec) && io::Sha256File(f) == a.sha256) continue;
          fs::create_directories(f.parent_path());
          fs::copy_file(cache_ / "assets" / a.sha256, f, fs::copy_options::overwrite_existing);
        }
        job->materialized = true;
      }
      {
        std::lock_guard<std::mutex> lock(mu_);
        queue_.push_back(Work{job, std::move(t)});
      }
      cv_.notify_one();
    }
    waiting_ = std::move(keep);
  }

  void Flush() {
    std::vector<Outgoing> out;
    {
      std::lock_guard<std::mutex> lock(mu_);
      out.swap(outbox_);
    }
    std::vector<Outgoing> keep;
    for (auto& r : out) {
      const std::string& run_id = r.job->ann.run_id;
      auto it = result_w_.find(run_id);
      if (it == result_w_.end()) {
        it = result_w_.emplace(run_id, std::make_unique<Writer<TaskResult>>(p_, RunPartition(run_id))).first;
      }
      if (it->second->MatchedReaders() == 0) {  // no coordinator yet (restarting): hold it
        keep.push_back(std::move(r));
        continue;
      }
      it->second->Write(r.result);
      ++sent_;
      if (o_.on_result && r.result.ok) {
        try {
          o_.on_result(p_, r.job->ann, r.result.payload);
        } catch (const std::exception& e) {
          Log("after " + io::PrintableName(r.result.job_id) + ": " + e.what());
        }
      }
    }
    if (!keep.empty()) {
      std::lock_guard<std::mutex> lock(mu_);
      outbox_.insert(outbox_.end(), std::make_move_iterator(keep.begin()), std::make_move_iterator(keep.end()));
    }
  }

  std::shared_ptr<ContextSlot> Slot(const std::string& key) {
    std::lock_guard<std::mutex> lock(mu_);
    auto& s = contexts_[key];
    if (!s) s = std::make_shared<ContextSlot>();
    // Keep the two most recent models (a new CMA-ES generation reuses the same key).
    recent_.erase(std::remove(recent_.begin(), recent_.end(), key), recent_.end());
    recent_.push_back(key);
    while (recent_.size() > 2) {
      contexts_.erase(recent_.front());
      recent_.erase(recent_.begin());
    }
    return s;
  }

  void TaskThread() {
    std::map<const jobs::JobContext*, std::unique_ptr<jobs::TaskRunner>> runners;
    std::shared_ptr<ContextSlot> last;  // keeps the context of the runners alive
    for (;;) {
      Work w;
      {
        std::unique_lock<std::mutex> lock(mu_);
        cv_.wait(lock, [&] { return quit_ || !queue_.empty(); });
        if (quit_) return;
        w = std::move(queue_.front());
        queue_.pop_front();
        ++running_;
        if (fault_.kind == "die" && ++started_ == fault_.n) {  // kill -9 while holding the lease
          std::fprintf(stderr, "gtos-%s: injecting fault 'die': SIGKILL at the start of %s task %u\n", o_.role.c_str(),
                       w.task.job_id.c_str(), w.task.task_id);
          std::fflush(stderr);
          raise(SIGKILL);
        }
      }
      TaskResult r;
      r.job_id = w.task.job_id;
      r.task_id = w.task.task_id;
      r.attempt = w.task.attempt;
      r.worker_id = id_;
      const auto t0 = Clock::now();
      try {
        std::shared_ptr<ContextSlot> slot = Slot(w.job->key);
        std::call_once(slot->once, [&] {
          try {
            jobs::JobEnvironment env{o_.lut_path, o_.log};
            slot->ctx = jobs::MakeJobContext(w.job->ann.kind, w.job->ann.spec,
                                              jobs::AssetLocator(cache_ / "jobs" / w.job->key.substr(0, 16)), env);
          } catch (const std::exception& e) {
            slot->error = e.what();
          }
        });
        if (!slot->ctx) throw Error("cannot set up job " + w.job->ann.job_id + ": " + slot->error);
        if (last != slot) {
          runners.clear();
          last = slot;
        }
        auto& runner = runners[slot->ctx.get()];
        if (!runner) runner = slot->ctx->NewRunner();
        r.payload = runner->Run(w.task.payload);
        r.ok = true;
      } catch (const std::exception& e) {
        r.ok = false;
        r.error = e.what();
        r.payload.clear();
      }
      r.compute_s = std::chrono::duration<double>(Clock::now() - t0).count();
      r.sha256 = io::Sha256Hex(r.payload);
      {
        std::lock_guard<std::mutex> lock(mu_);
        ++produced_;
        if (fault_.n == produced_ && fault_.kind != "die") {
          if (fault_.kind == "corrupt" && !r.payload.empty()) r.payload[r.payload.size() / 2] ^= 0x5A;
          if (fault_.kind == "version") r.protocol_version = kProtocolVersion + 1;
          if (fault_.kind == "fail") {
            r.ok = false;
            r.error = "injected fault (--fault fail)";
          }
          std::fprintf(stderr, "gtos-%s: injecting fault '%s' into the result of %s task %u\n", o_.role.c_str(),
                       fault_.kind.c_str(), r.job_id.c_str(), r.task_id);
        }
        outbox_.push_back(Outgoing{w.job, std::move(r)});
        --running_;
      }
      ws_.Wake();
    }
  }

  TaskServerOptions o_;
  const std::atomic<bool>* stop_;
  Fault fault_;
  std::string id_;
  fs::path cache_;
  Participant p_;
  Reader<JobAnnouncement> job_r_;
  Reader<Asset> asset_r_;
  Reader<TaskAssignment> task_r_;
  Writer<WorkerStatus> status_w_;
  std::map<std::string, std::unique_ptr<Writer<TaskResult>>> result_w_;
  WaitSet ws_;

  std::map<std::string, std::shared_ptr<Job>> jobs_;
  std::set<std::string> have_assets_;
  std::set<std::string> warned_;
  struct Waiting {
    TaskAssignment task;
    Clock::time_point since;
  };
  std::vector<Waiting> waiting_;
  std::set<std::string> wanted_;  // asset ids named by accepted jobs
  std::map<std::string, std::string> pending_;  // assets no accepted job names (yet)
  std::deque<std::string> pending_order_;
  std::size_t pending_bytes_ = 0;
  long sent_ = 0;

  std::mutex mu_;
  std::condition_variable cv_;
  std::deque<Work> queue_;
  std::vector<Outgoing> outbox_;
  std::map<std::string, std::shared_ptr<ContextSlot>> contexts_;
  std::vector<std::string> recent_;
  int running_ = 0;
  long produced_ = 0;
  long started_ = 0;
  bool quit_ = false;
};

}  // namespace

const std::atomic<bool>* InstallStopSignals() {
  struct sigaction sa{};
  sa.sa_handler = OnSignal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  return &g_stop;
}

int ServeTasks(const TaskServerOptions& options, const std::atomic<bool>* stop) {
  Worker w(options, stop);
  return w.Run();
}

}  // namespace gtos::dds
