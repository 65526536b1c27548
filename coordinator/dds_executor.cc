#include "coordinator/dds_executor.h"

#include <time.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <deque>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "common/core/error.h"
#include "common/core/file.h"
#include "common/io/sha256.h"

namespace gtos::coord {
namespace {

using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }

double ProcessCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

std::string ReadFileBytes(const std::filesystem::path& p) { return ReadRegularFile(p, "asset"); }

struct WorkerInfo {
  dds::WorkerStatus status;
  std::string participant;  // GUID hex of its participant
  Clock::time_point last_seen;
  bool lost = false;
  int outstanding = 0;      // tasks this coordinator leased to it and has not got back
};

struct Lease {
  std::string worker;
  std::uint32_t attempt = 0;
  Clock::time_point since;
};

}  // namespace

struct DdsJobExecutor::Impl {
  dds::Participant* p;
  JobStore* store;
  std::string run_id;
  DdsExecutorOptions o;
  dds::Writer<dds::JobAnnouncement> job_w;
  dds::Writer<dds::Asset> asset_w;
  dds::Writer<dds::TaskAssignment> task_w;
  dds::Writer<dds::JobProgress> progress_w;
  dds::Reader<dds::TaskResult> result_r;
  dds::Reader<dds::WorkerStatus> status_r;
  dds::WaitSet ws;
  std::set<std::string> published_assets;
  std::map<std::string, WorkerInfo> workers;

  Impl(dds::Participant* part, JobStore* st, std::string run, DdsExecutorOptions opts)
      : p(part),
        store(st),
        run_id(std::move(run)),
        o(opts),
        job_w(*p, dds::RunPartition(run_id)),
        asset_w(*p, dds::RunPartition(run_id)),
        task_w(*p, dds::RunPartition(run_id)),
        progress_w(*p, dds::RunPartition(run_id)),
        result_r(*p, dds::RunPartition(run_id)),
        status_r(*p, dds::kWorkersPartition),
        ws(*p) {
    ws.Attach(result_r.get());
    ws.Attach(status_r.get());
  }

  void Log(const std::string& line) const {
    if (o.log) std::fprintf(stderr, "gtos-coordinator: %s\n", line.c_str());
  }
};

DdsJobExecutor::DdsJobExecutor(dds::Participant* participant, JobStore* store, std::string run_id,
                               DdsExecutorOptions options)
    : impl_(std::make_unique<Impl>(participant, store, std::move(run_id), options)) {}

DdsJobExecutor::~DdsJobExecutor() = default;

std::vector<std::string> DdsJobExecutor::Run(const jobs::JobSpec& job, const std::vector<std::string>& payloads,
                                             const jobs::ProgressFn& progress) {
  Impl& m = *impl_;
  const auto t0 = Clock::now();
  const double cpu0 = ProcessCpuSeconds();
  const auto n = static_cast<std::uint32_t>(payloads.size());
  m.store->OpenJob(job.job_id, job.kind, job.spec, payloads);
  std::map<std::uint32_t, std::string> done = m.store->Results(job.job_id, n);
  for (const auto& [t, r] : done) {  // a stored result is checked like a fresh one
    try {
      jobs::CheckResult(job.kind, r);
    } catch (const std::exception& e) {
      throw Error(m.store->path().string() + ": stored result of " + job.job_id + " task " + std::to_string(t) +
                  " is not a valid " + job.kind + " result (" + e.what() + "; use a new --run-dir)");
    }
  }
  stats_.resumed += static_cast<std::int64_t>(done.size());
  if (!done.empty()) m.Log(job.job_id + ": " + std::to_string(done.size()) + " of " + std::to_string(n) + " tasks already stored; resuming");

  // Assets, then the job (readers that see the job can fetch everything it names).
  dds::JobAnnouncement ann;
  ann.job_id = job.job_id;
  ann.run_id = m.run_id;
  ann.kind = job.kind;
  ann.spec = job.spec;
  ann.num_tasks = n;
  ann.active = true;
  for (const jobs::AssetFile& a : job.assets) {
    ann.assets.push_back({a.name, a.sha256});
    if (m.published_assets.insert(a.sha256).second) {
      dds::Asset asset;
      asset.asset_id = a.sha256;
      asset.data = ReadFileBytes(a.source);
      if (io::Sha256Hex(asset.data) != a.sha256) throw Error(a.source.string() + ": changed while the run used it");
      m.asset_w.Write(asset);
    }
  }
  m.job_w.Write(ann);

  std::map<std::uint32_t, Lease> leases;
  std::map<std::uint32_t, int> failures;
  std::deque<std::uint32_t> pending;
  for (std::uint32_t t = 0; t < n; ++t) {
    if (!done.count(t)) pending.push_back(t);
  }
  std::map<std::uint32_t, std::uint32_t> attempts;
  std::string fail_reason;
  auto requeue = [&](std::uint32_t t, const char* why) {
    auto it = leases.find(t);
    if (it != leases.end()) {
      auto w = m.workers.find(it->second.worker);
      if (w != m.workers.end()) w->second.outstanding = std::max(0, w->second.outstanding - 1);
      leases.erase(it);
    }
    if (!done.count(t) && std::find(pending.begin(), pending.end(), t) == pending.end()) {
      pending.push_front(t);
      ++stats_.reassigned;
      (void)why;
    }
  };
  auto fail_task = [&](std::uint32_t t, const std::string& reason) {
    m.store->RecordFailure(job.job_id, t, reason);
    if (++failures[t] > m.o.max_failures && fail_reason.empty()) {
      fail_reason = "task " + std::to_string(t) + " failed " + std::to_string(failures[t]) + " times; last: " + reason;
    }
    requeue(t, "failed");
  };

  auto last_progress = Clock::now() - std::chrono::seconds(10);
  auto last_match_check = Clock::now() - std::chrono::seconds(10);
  auto no_worker_since = Clock::now();
  bool warned_no_worker = false;
  std::set<std::string> matched;  // participants whose task reader our task writer matches
  const std::string role = jobs::RoleOf(job.kind);
  const std::uint32_t resumed_here = static_cast<std::uint32_t>(done.size());

  auto publish_progress = [&](const std::string& state) {
    dds::JobProgress pr;
    pr.job_id = job.job_id;
    pr.run_id = m.run_id;
    pr.stage = job.kind;
    pr.done = static_cast<std::uint32_t>(done.size());
    pr.total = n;
    const double el = Seconds(t0, Clock::now());
    const double fresh = static_cast<double>(done.size() - resumed_here);
    pr.rate = el > 0 ? fresh / el : 0.0;
    pr.eta_s = pr.rate > 0 ? static_cast<double>(n - done.size()) / pr.rate : -1.0;
    pr.state = state;
    pr.metrics = metrics_;
    m.progress_w.Write(pr);
  };

  while (done.size() < n && fail_reason.empty()) {
    const auto now = Clock::now();
    // Workers: heartbeats, liveliness.
    for (auto& s : m.status_r.Take()) {
      const std::string id = s.data.worker_id;
      if (!s.valid || !s.alive) {
        auto it = m.workers.find(id);
        if (it != m.workers.end() && !it->second.lost) {
          it->second.lost = true;
          m.Log("worker " + id + " lost liveliness");
        }
        continue;
      }
      WorkerInfo& w = m.workers[id];
      const bool fresh = w.participant.empty() || w.lost;
      w.status = s.data;
      w.last_seen = now;
      w.lost = false;
      if (w.participant.empty()) w.participant = dds::PublicationParticipant(m.status_r.get(), s.publication);
      if (fresh) {
        std::string why;
        if (s.data.protocol_version != dds::kProtocolVersion) {
          why = " — ignored: protocol " + std::to_string(s.data.protocol_version) + ", this coordinator speaks " +
                std::to_string(dds::kProtocolVersion);
        } else if (s.data.software_version != dds::SoftwareVersion()) {
          why = " — ignored: build " + s.data.software_version + ", this coordinator is " + dds::SoftwareVersion();
        }
        m.Log("worker " + id + " (" + s.data.role + ", " + std::to_string(s.data.cores) + " cores, host " + s.data.host +
              ") joined" + why);
      }
    }
    for (auto& [id, w] : m.workers) {
      if (!w.lost && Seconds(w.last_seen, now) > m.o.worker_timeout_s) {
        w.lost = true;
        m.Log("worker " + id + " sent no heartbeat for " + std::to_string(static_cast<int>(m.o.worker_timeout_s)) + " s");
      }
    }
    // Leases of lost workers, expired leases.
    std::vector<std::uint32_t> back;
    for (const auto& [t, l] : leases) {
      const auto w = m.workers.find(l.worker);
      if (w == m.workers.end() || w->second.lost) back.push_back(t);
      else if (Seconds(l.since, now) > m.o.lease_s) back.push_back(t);
    }
    if (!back.empty()) {
      m.Log(job.job_id + ": leasing " + std::to_string(back.size()) + " task(s) again (worker lost or lease expired)");
      for (std::uint32_t t : back) requeue(t, "lost");
    }
    for (auto& [id, w] : m.workers) {
      if (w.lost) w.outstanding = 0;
    }

    // Results.
    for (auto& s : m.result_r.Take()) {
      if (!s.valid) continue;
      const dds::TaskResult& r = s.data;
      if (r.job_id != job.job_id) continue;  // a late result of an earlier job
      const auto lease = leases.find(r.task_id);
      auto reject = [&](const std::string& why) {
        ++stats_.rejected;
        m.Log(job.job_id + ": rejected the result of task " + std::to_string(r.task_id) + " from " + r.worker_id + ": " + why);
        if (r.task_id < n && !done.count(r.task_id)) fail_task(r.task_id, "rejected result: " + why);
      };
      if (r.protocol_version != dds::kProtocolVersion) {
        reject("protocol version " + std::to_string(r.protocol_version) + " (expected " + std::to_string(dds::kProtocolVersion) + ")");
        continue;
      }
      if (r.task_id >= n) {
        reject("task id out of range");
        continue;
      }
      if (done.count(r.task_id)) {
        ++stats_.duplicates;
        continue;
      }
      if (!r.ok) {
        ++stats_.failed;
        m.Log(job.job_id + ": task " + std::to_string(r.task_id) + " failed on " + r.worker_id + ": " + r.error);
        fail_task(r.task_id, r.error);
        continue;
      }
      if (io::Sha256Hex(r.payload) != r.sha256) {
        reject("payload does not match its SHA-256");
        continue;
      }
      try {
        jobs::CheckResult(job.kind, r.payload);
      } catch (const std::exception& e) {
        reject(e.what());
        continue;
      }
      if (m.store->StoreResult(job.job_id, r.task_id, r.payload, r.sha256, r.worker_id, r.attempt)) ++stats_.stored;
      else ++stats_.duplicates;
      stats_.worker_compute_s += r.compute_s;
      done[r.task_id] = r.payload;
      if (lease != leases.end()) {
        auto w = m.workers.find(lease->second.worker);
        if (w != m.workers.end()) w->second.outstanding = std::max(0, w->second.outstanding - 1);
        leases.erase(lease);
      }
      // A task done by someone else may still be listed as pending (leased again meanwhile).
      pending.erase(std::remove(pending.begin(), pending.end(), r.task_id), pending.end());
    }
    if (!fail_reason.empty()) break;

    // Assign.
    if (Seconds(last_match_check, now) > 0.25) {
      const auto v = dds::MatchedReaderParticipants(m.task_w.get());
      matched = std::set<std::string>(v.begin(), v.end());
      last_match_check = now;
    }
    bool any_eligible = false;
    for (auto& [id, w] : m.workers) {
      if (w.lost || w.status.role != role || w.status.protocol_version != dds::kProtocolVersion ||
          w.status.software_version != dds::SoftwareVersion() || !matched.count(w.participant)) {
        continue;
      }
      any_eligible = true;
      const int cap = static_cast<int>(std::max<std::uint32_t>(1, w.status.cores));
      while (w.outstanding < cap && !pending.empty()) {
        const std::uint32_t t = pending.front();
        pending.pop_front();
        if (done.count(t)) continue;
        dds::TaskAssignment a;
        a.job_id = job.job_id;
        a.task_id = t;
        a.attempt = ++attempts[t];
        a.worker_id = id;
        a.payload = payloads[t];
        m.task_w.Write(a);
        m.store->RecordAttempt(job.job_id, t);
        leases[t] = Lease{id, a.attempt, now};
        ++w.outstanding;
        ++stats_.assigned;
      }
    }
    if (any_eligible) {
      no_worker_since = now;
      warned_no_worker = false;
    } else if (!warned_no_worker && Seconds(no_worker_since, now) > m.o.no_worker_warning_s) {
      warned_no_worker = true;
      m.Log(job.job_id + ": waiting for a " + role + " (none eligible for " +
            std::to_string(static_cast<int>(m.o.no_worker_warning_s)) + " s: start gtos-" + role +
            " with the same CYCLONEDDS_URI and GTOS_DDS_DOMAIN, and the same build; listening on " +
            m.p->Listening(dds::RunPartition(m.run_id)) + ")");
    }

    if (Seconds(last_progress, now) > 0.5) {
      publish_progress("running");
      if (progress) progress(static_cast<int>(done.size()), static_cast<int>(n));
      last_progress = now;
    }
    m.ws.Wait(0.1);
  }

  stats_.wall_s += Seconds(t0, Clock::now());
  stats_.coordinator_cpu_s += ProcessCpuSeconds() - cpu0;
  ann.active = false;
  m.job_w.Write(ann);
  if (!fail_reason.empty()) {
    m.store->SetJobState(job.job_id, "failed: " + fail_reason);
    publish_progress("failed: " + fail_reason);
    throw Error(job.job_id + ": " + fail_reason);
  }
  m.store->SetJobState(job.job_id, "done");
  publish_progress("done");
  if (progress) progress(static_cast<int>(n), static_cast<int>(n));
  std::vector<std::string> out(n);
  for (auto& [t, r] : done) out[t] = std::move(r);
  return out;
}

}  // namespace gtos::coord
