#include "coordinator/dds_executor.h"

#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "common/core/error.h"
#include "common/core/file.h"
#include "common/io/safe_path.h"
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
  std::string participant;  // GUID hex of the participant its id is bound to
  Clock::time_point last_seen;
  bool lost = false;
  std::int64_t returned = 0;          // results accepted from it
  int expiries = 0;                   // leases that expired since its last accepted result
  Clock::time_point backoff_until{};  // no new lease before this
  int rejected = 0;                   // malformed results it sent while holding the lease
  bool excluded = false;              // kMaxRejected reached: no lease for the rest of the run
};

struct Lease {
  std::string worker, participant;
  std::uint32_t attempt = 0;
  Clock::time_point since;
  bool expired = false;
};

// Text from a peer (ids, hosts, errors) as it may appear in a log line: no control bytes.
std::string P(const std::string& s) { return io::PrintableName(s); }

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
  std::map<dds_instance_handle_t, std::string> status_writers, result_writers;  // publication -> participant
  std::set<std::string> said;  // lines logged once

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
  // true the first time `key` is seen (bounded: a flood of distinct keys stops being logged).
  bool Once(const std::string& key) { return said.size() < 10000 && said.insert(key).second; }

  // The participant of the writer of a sample, "" when that writer is gone.
  static std::string Sender(dds_entity_t reader, std::map<dds_instance_handle_t, std::string>* cache,
                            dds_instance_handle_t publication) {
    const auto it = cache->find(publication);
    if (it != cache->end()) return it->second;
    std::string who = dds::PublicationParticipant(reader, publication);
    if (!who.empty()) {
      if (cache->size() > 4096) cache->clear();
      (*cache)[publication] = who;
    }
    return who;
  }

  // Heartbeats and liveliness of workers, each id bound to the participant that announced it.
  void ReadStatus(Clock::time_point now) {
    for (auto& s : status_r.Take()) {
      const std::string id = s.data.worker_id;
      const auto it = workers.find(id);
      const std::string sender = Sender(status_r.get(), &status_writers, s.publication);
      if (!s.valid || !s.alive) {
        if (it == workers.end() || it->second.lost) continue;
        WorkerInfo& w = it->second;
        if (!sender.empty() && sender != w.participant) continue;  // another participant disposed "its" instance
        if (sender.empty()) {  // the writer is gone: lost unless the bound participant still writes
          const std::vector<std::string> alive = dds::MatchedWriterParticipants(status_r.get());
          if (std::find(alive.begin(), alive.end(), w.participant) != alive.end()) continue;
        }
        w.lost = true;
        Log("worker " + P(id) + " lost liveliness");
        continue;
      }
      if (sender.empty()) continue;  // from a writer that is gone already
      if (it != workers.end() && it->second.participant != sender && !it->second.lost) {
        if (Once("twin " + id + " " + sender)) {
          Log("worker id '" + P(id) + "' is announced by a second participant (" + sender.substr(0, 8) +
              "...) while the first lives; ignoring the second (two workers with one --id, or a peer posing as one)");
        }
        continue;
      }
      WorkerInfo& w = workers[id];
      const bool fresh = w.participant != sender || w.lost;
      if (w.participant != sender) {  // a new process under this id: it starts from nothing
        w = WorkerInfo{};
        w.participant = sender;
      }
      w.status = s.data;
      w.last_seen = now;
      w.lost = false;
      if (fresh) {
        std::string why;
        if (s.data.protocol_version != dds::kProtocolVersion) {
          why = " — ignored: protocol " + std::to_string(s.data.protocol_version) + ", this coordinator speaks " +
                std::to_string(dds::kProtocolVersion);
        } else if (s.data.software_version != dds::SoftwareVersion()) {
          why = " — ignored: build " + P(s.data.software_version) + ", this coordinator is " + dds::SoftwareVersion();
        }
        Log("worker " + P(id) + " (" + P(s.data.role) + ", " + std::to_string(s.data.cores) + " cores, host " +
            P(s.data.host) + ") joined" + why);
      }
    }
    for (auto& [id, w] : workers) {
      if (!w.lost && Seconds(w.last_seen, now) > o.worker_timeout_s) {
        w.lost = true;
        Log("worker " + P(id) + " sent no heartbeat for " + std::to_string(static_cast<int>(o.worker_timeout_s)) + " s");
      }
    }
  }

  // The lease's holder is the same live process that took it.
  bool Live(const Lease& l) const {
    const auto w = workers.find(l.worker);
    return w != workers.end() && !w->second.lost && !w->second.excluded && w->second.participant == l.participant;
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
  const OpenedJob opened = m.store->OpenJob(job, payloads);
  if (opened.recomputed) {
    stats_.recomputed += opened.discarded;
    m.Log(job.job_id + ": stored with other inputs than now (" + opened.changed + "); its " +
          std::to_string(opened.discarded) + " stored result(s) are discarded and computed again");
  }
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

  std::map<std::uint32_t, std::vector<Lease>> leases;  // the live leases of each task
  std::map<std::uint32_t, int> failures;
  std::map<std::uint32_t, std::set<std::string>> failed_on;  // workers a task failed on
  std::deque<std::uint32_t> pending;                         // tasks that need a (new) lease
  std::vector<char> in_pending(n, 0);                        // (membership in O(1): a flood costs nothing)
  for (std::uint32_t t = 0; t < n; ++t) {
    if (!done.count(t)) {
      pending.push_back(t);
      in_pending[t] = 1;
    }
  }
  std::map<std::uint32_t, std::uint32_t> attempts = m.store->Attempts(job.job_id);  // go on after a restart
  std::string fail_reason;
  const std::string role = jobs::RoleOf(job.kind);
  // Back on the pending list when no live, unexpired lease of it is left.
  auto requeue = [&](std::uint32_t t) {
    if (done.count(t) || in_pending[t]) return;
    if (const auto it = leases.find(t); it != leases.end()) {
      for (const Lease& l : it->second) {
        if (!l.expired) return;
      }
    }
    pending.push_front(t);
    in_pending[t] = 1;
    ++stats_.reassigned;
  };
  auto release = [&](std::uint32_t t, const std::string& worker, std::uint32_t attempt) {
    const auto it = leases.find(t);
    if (it == leases.end()) return;
    auto& v = it->second;
    v.erase(std::remove_if(v.begin(), v.end(), [&](const Lease& l) { return l.worker == worker && l.attempt == attempt; }),
            v.end());
    if (v.empty()) leases.erase(it);
  };
  auto fail_task = [&](std::uint32_t t, const std::string& worker, const std::string& reason) {
    m.store->RecordFailure(job.job_id, t, reason);
    failed_on[t].insert(worker);
    if (++failures[t] > m.o.max_failures && fail_reason.empty()) {
      fail_reason = "task " + std::to_string(t) + " failed " + std::to_string(failures[t]) + " times; last: " + reason;
    }
    requeue(t);
  };

  auto last_progress = Clock::now() - std::chrono::seconds(10);
  auto last_match_check = Clock::now() - std::chrono::seconds(10);
  auto no_worker_since = Clock::now();
  bool warned_no_worker = false;
  std::string lost_holder;              // a lost worker that held a lease of this job, while none is eligible
  Clock::time_point lost_since{};
  std::set<std::string> matched;  // participants whose task reader our task writer matches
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
    m.ReadStatus(now);
    // Leases of lost or excluded workers (or of a process replaced under the same id) end; the
    // others expire after lease_s, and their task is leased to another worker as well.
    std::map<std::string, int> back;
    std::map<std::string, std::vector<std::uint32_t>> expired;
    std::vector<std::uint32_t> changed;
    for (auto lt = leases.begin(); lt != leases.end();) {
      auto& v = lt->second;
      for (auto it = v.begin(); it != v.end();) {
        if (!m.Live(*it)) {
          ++back[it->worker];
          it = v.erase(it);
          changed.push_back(lt->first);
          continue;
        }
        if (!it->expired && Seconds(it->since, now) > m.o.lease_s) {
          it->expired = true;
          ++stats_.expired;
          expired[it->worker].push_back(lt->first);
          changed.push_back(lt->first);
        }
        ++it;
      }
      lt = v.empty() ? leases.erase(lt) : std::next(lt);
    }
    for (const std::uint32_t t : changed) requeue(t);
    for (const auto& [id, k] : back) {
      const auto w = m.workers.find(id);
      const bool lost = w == m.workers.end() || w->second.lost;
      m.Log(job.job_id + ": leasing " + std::to_string(k) + " task(s) of worker " + P(id) + " again (" +
            (lost ? "lost" : w->second.excluded ? "excluded" : "a new process under its id") + ")");
      if (lost) lost_holder = id;
    }
    for (const auto& [id, ts] : expired) {
      WorkerInfo& w = m.workers[id];
      ++w.expiries;
      const double backoff = std::min(m.o.lease_s * std::ldexp(1.0, std::min(w.expiries - 1, 20)), std::max(m.o.lease_s, 3600.0));
      w.backoff_until = now + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(backoff));
      m.Log(job.job_id + ": the lease of " + std::to_string(ts.size()) + " task(s) (first: task " + std::to_string(ts.front()) +
            ") on worker " + P(id) + " expired after " + std::to_string(static_cast<long long>(m.o.lease_s)) +
            " s; leasing them to another worker as well, and none to " + P(id) + " for " +
            std::to_string(static_cast<long long>(backoff)) + " s");
    }

    // Results: only from the live holder of the task's lease, by its participant.
    for (auto& s : m.result_r.Take()) {
      if (!s.valid) continue;
      const dds::TaskResult& r = s.data;
      if (r.job_id != job.job_id) continue;  // a late result of an earlier job, or another run's
      if (r.task_id < n && done.count(r.task_id)) {
        ++stats_.duplicates;
        continue;
      }
      const std::string sender = Impl::Sender(m.result_r.get(), &m.result_writers, s.publication);
      const Lease* lease = nullptr;
      if (const auto lt = r.task_id < n ? leases.find(r.task_id) : leases.end(); lt != leases.end()) {
        for (const Lease& l : lt->second) {
          if (l.worker == r.worker_id && l.attempt == r.attempt) lease = &l;
        }
      }
      std::string why;
      if (r.task_id >= n) why = "task id out of range";
      else if (lease == nullptr) why = "it holds no lease of that task for attempt " + std::to_string(r.attempt);
      else if (sender.empty() || sender != lease->participant) why = "sent by another participant than the lease holder's";
      if (!why.empty()) {
        ++stats_.dropped;
        if (m.Once("drop " + job.job_id + " " + sender + " " + r.worker_id)) {
          m.Log(job.job_id + ": dropped the result of task " + std::to_string(r.task_id) + " from '" + P(r.worker_id) +
                "' (participant " + (sender.empty() ? std::string("unknown") : sender.substr(0, 8)) + "...): " + why +
                "; further results from this sender for this job are dropped without a line");
        }
        continue;
      }
      const std::string holder = lease->worker;
      const std::uint32_t t = r.task_id;
      WorkerInfo& w = m.workers[holder];
      auto reject = [&](const std::string& why_bad) {
        ++stats_.rejected;
        m.Log(job.job_id + ": rejected the result of task " + std::to_string(t) + " from " + P(holder) + ": " + why_bad);
        release(t, holder, r.attempt);
        if (++w.rejected >= kMaxRejected && !w.excluded) {
          w.excluded = true;
          m.Log("worker " + P(holder) + " sent " + std::to_string(w.rejected) +
                " rejected results; it gets no more tasks in this run");
        }
        fail_task(t, holder, "rejected result from " + P(holder) + ": " + why_bad);
      };
      if (r.protocol_version != dds::kProtocolVersion) {
        reject("protocol version " + std::to_string(r.protocol_version) + " (expected " + std::to_string(dds::kProtocolVersion) + ")");
        continue;
      }
      if (!r.ok) {
        ++stats_.failed;
        m.Log(job.job_id + ": task " + std::to_string(t) + " failed on " + P(holder) + ": " + P(r.error));
        release(t, holder, r.attempt);
        fail_task(t, holder, P(r.error));
        continue;
      }
      if (io::Sha256Hex(r.payload) != r.sha256) {
        reject("payload does not match its SHA-256");
        continue;
      }
      try {
        jobs::CheckResult(job.kind, r.payload);
      } catch (const std::exception& e) {
        reject(P(e.what()));
        continue;
      }
      if (m.store->StoreResult(job.job_id, t, r.payload, r.sha256, holder, r.attempt)) ++stats_.stored;
      else ++stats_.duplicates;
      stats_.worker_compute_s += r.compute_s;
      done[t] = r.payload;
      ++w.returned;
      w.expiries = 0;
      w.backoff_until = {};
      leases.erase(t);  // every other lease of it ends too
      if (in_pending[t]) {
        pending.erase(std::remove(pending.begin(), pending.end(), t), pending.end());
        in_pending[t] = 0;
      }
    }
    if (!fail_reason.empty()) break;

    // Assign.
    if (Seconds(last_match_check, now) > 0.25) {
      const auto v = dds::MatchedReaderParticipants(m.task_w.get());
      matched = std::set<std::string>(v.begin(), v.end());
      last_match_check = now;
    }
    std::vector<std::string> eligible;
    for (const auto& [id, w] : m.workers) {
      if (!w.lost && !w.excluded && w.status.role == role && w.status.protocol_version == dds::kProtocolVersion &&
          w.status.software_version == dds::SoftwareVersion() && matched.count(w.participant)) {
        eligible.push_back(id);
      }
    }
    std::map<std::string, int> held;
    for (const auto& [t, v] : leases) {
      for (const Lease& l : v) ++held[l.worker];
    }
    auto holds = [&](std::uint32_t t, const std::string& id) {
      const auto it = leases.find(t);
      if (it == leases.end()) return false;
      for (const Lease& l : it->second) {
        if (l.worker == id) return true;
      }
      return false;
    };
    // A task goes to a worker it failed on only when every eligible worker failed it.
    auto may_take = [&](std::uint32_t t, const std::string& id) {
      if (done.count(t) || holds(t, id)) return false;
      const auto f = failed_on.find(t);
      if (f == failed_on.end() || !f->second.count(id)) return true;
      for (const std::string& e : eligible) {
        if (!f->second.count(e)) return false;
      }
      return true;
    };
    pending.erase(std::remove_if(pending.begin(), pending.end(),
                                 [&](std::uint32_t t) {
                                   if (!done.count(t)) return false;
                                   in_pending[t] = 0;
                                   return true;
                                 }),
                  pending.end());
    for (const std::string& id : eligible) {
      WorkerInfo& w = m.workers[id];
      if (now < w.backoff_until) continue;
      // At most one task more than it has returned, never more than its cores.
      const std::int64_t cap = std::min<std::int64_t>(std::max<std::uint32_t>(1, w.status.cores), 1 + w.returned);
      while (held[id] < cap) {
        const auto it = std::find_if(pending.begin(), pending.end(), [&](std::uint32_t t) { return may_take(t, id); });
        if (it == pending.end()) break;
        const std::uint32_t t = *it;
        pending.erase(it);
        in_pending[t] = 0;
        dds::TaskAssignment a;
        a.job_id = job.job_id;
        a.task_id = t;
        a.attempt = ++attempts[t];
        a.worker_id = id;
        a.payload = payloads[t];
        m.task_w.Write(a);
        m.store->RecordAttempt(job.job_id, t);
        leases[t].push_back(Lease{id, w.participant, a.attempt, now, false});
        ++held[id];
        ++stats_.assigned;
      }
    }
    if (!eligible.empty()) {
      no_worker_since = now;
      warned_no_worker = false;
      lost_holder.clear();
    } else {
      if (!warned_no_worker && Seconds(no_worker_since, now) > m.o.no_worker_warning_s) {
        warned_no_worker = true;
        m.Log(job.job_id + ": waiting for a " + role + " (none eligible for " +
              std::to_string(static_cast<int>(m.o.no_worker_warning_s)) + " s: start gtos-" + role +
              " with the same CYCLONEDDS_URI and GTOS_DDS_DOMAIN, and the same build; listening on " +
              m.p->Listening(dds::RunPartition(m.run_id)) + ")");
      }
      if (!lost_holder.empty()) {
        if (lost_since == Clock::time_point{}) lost_since = now;
        if (m.o.lost_timeout_s > 0 && Seconds(lost_since, now) > m.o.lost_timeout_s) {
          fail_reason = "the " + role + " " + P(lost_holder) + " holding its task(s) was lost and no " + role +
                        " came back within " + std::to_string(static_cast<long long>(m.o.lost_timeout_s)) +
                        " s (start gtos-" + role + " with the same CYCLONEDDS_URI and GTOS_DDS_DOMAIN, then run the " +
                        "same command again: the run resumes)";
        }
      }
    }
    if (lost_holder.empty()) lost_since = {};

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
