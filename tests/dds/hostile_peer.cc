// Test tool: an uncredentialed participant on the bus that behaves as a hostile peer would
// (tests/dds/pipeline_test.sh, tests/hostile/hostile_test.sh).
//
//   gtos_hostile_peer worker WORKER_ID ESCAPE_DIR SECONDS
//     announces jobs whose asset names try to leave the worker's job folder (../ chains to
//     ESCAPE_DIR/escape-rel, the absolute ESCAPE_DIR/escape-abs, backslashes, empty and control
//     names, duplicates, a non-hex asset id), publishes their assets, an asset above the worker's
//     size limit for a job with a valid name, a job of a real kind with a garbage spec, a job whose
//     spec is 100,000 nested brackets, and tasks for a job that is never announced; assigns a task
//     of each job to WORKER_ID and waits for the results. Prints one line per result; exit 0 when
//     every refused job came back refused and the garbage jobs came back failed, 1 otherwise.
//   gtos_hostile_peer results RUN_ID JOB_ID SECONDS
//     publishes well-formed results (valid SHA-256) with out-of-range task ids for JOB_ID,
//     twice a second: a coordinator must reject them and go on.
//   gtos_hostile_peer bus RUN_ID HONEST_ID SECONDS OUT_FILE
//     attacks a run's leases from three participants until SECONDS pass or SIGTERM, then writes
//     its counts to OUT_FILE: "fake64" announces 64 cores with the run's build and takes leases it
//     never returns; a twin announces HONEST_ID (another participant's worker id) with 64 cores
//     and disposes that id's status; a hijacker forges, for every lease it sees assigned, a
//     result with the lease's task, attempt and worker id (the payload a real result of another
//     task of the job, so it would pass the kind's check), and sends TASK_FAILED and garbage
//     results for tasks nobody leased to it. A coordinator must store none of them, count none
//     against a task, lease fake64 at most one task at a time and back off from it.
//   gtos_hostile_peer monitor SECONDS
//     publishes progress and worker statuses whose ids, hosts, stages and states hold terminal
//     escape sequences (clear screen, window title) and invalid UTF-8, and whose metrics are
//     100,000 nested brackets, truncated JSON and a duplicate key.
//   gtos_hostile_peer publish SECONDS NAME=FILE[:SIDECAR_FILE][@VERSION]...
//     publishes each file as a model of that name (sidecar: the file's text, default "{}"),
//     with VERSION (default: now in ms), under run id "hostile".
//   gtos_hostile_peer forge-bundle IN OUT KEY VALUE
//     writes IN (a racer bundle) to OUT with the first "KEY":VALUE of its header replaced (KEY
//     "+dup": a duplicate "decisions" key first), lengths and checksum made right again.
//   gtos_hostile_peer checkjson FILE
//     exit 0 when every line of FILE is one strict JSON value (a test's check of --json output).
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "common/core/file.h"
#include "common/dds/dds.h"
#include "common/io/json_file.h"
#include "common/io/sha256.h"
#include "tests/support/forge_bundle.h"

namespace {

using Clock = std::chrono::steady_clock;
namespace d = gtos::dds;

double Since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

int Worker(const std::string& worker_id, const std::string& escape, double seconds) {
  d::Participant p;
  const std::string run = "hostile";
  d::Writer<d::JobAnnouncement> job_w(p, d::RunPartition(run));
  d::Writer<d::Asset> asset_w(p, d::RunPartition(run));
  d::Writer<d::TaskAssignment> task_w(p, d::RunPartition(run));
  d::Reader<d::TaskResult> result_r(p, d::RunPartition(run));

  d::Asset payload;
  payload.asset_id = gtos::io::Sha256Hex("written by a hostile peer\n");
  payload.data = "written by a hostile peer\n";
  d::Asset big;
  big.data.assign(3u << 20, 'B');  // 3 MiB: above a worker started with --max-asset-mib 1
  big.asset_id = gtos::io::Sha256Hex(big.data);

  // job suffix -> (asset name, asset id); every one of them must be refused.
  std::vector<std::pair<std::string, d::AssetRef>> refused = {
      {"rel", {"../../../../escape-rel", payload.asset_id}},
      {"deep", {"track/../../../../../escape-rel2", payload.asset_id}},
      {"abs", {escape + "/escape-abs", payload.asset_id}},
      {"backslash", {"..\\..\\escape-bs", payload.asset_id}},
      {"empty", {"", payload.asset_id}},
      {"ctrl", {std::string("a\nb"), payload.asset_id}},
      {"dot", {"./././x", payload.asset_id}},
      {"badid", {"population.csv", "../../../../escape-id"}},
  };
  std::vector<d::JobAnnouncement> jobs;
  for (const auto& [suffix, ref] : refused) {
    d::JobAnnouncement a;
    a.job_id = run + "/" + suffix + "/0";
    a.run_id = run;
    a.kind = "synthesize.eval";
    a.spec = "{}";
    a.assets = {ref};
    a.num_tasks = 1;
    jobs.push_back(a);
  }
  {  // the same valid name twice
    d::JobAnnouncement a = jobs.front();
    a.job_id = run + "/dup/0";
    a.assets = {{"x.csv", payload.asset_id}, {"x.csv", payload.asset_id}};
    jobs.push_back(a);
    refused.push_back({"dup", {}});
  }
  d::JobAnnouncement big_job = jobs.front();
  big_job.job_id = run + "/big/0";
  big_job.assets = {{"big.bin", big.asset_id}};
  d::JobAnnouncement garbage = jobs.front();
  garbage.job_id = run + "/garbage/0";
  garbage.assets = {{"population.csv", payload.asset_id}};
  garbage.spec = "{\"not\": \"a synthesize spec\"";
  d::JobAnnouncement deep = garbage;  // 100,000 nested brackets: refused, the worker does not crash
  deep.job_id = run + "/nested/0";
  deep.spec = std::string(100000, '[') + std::string(100000, ']');
  jobs.push_back(big_job);
  jobs.push_back(garbage);
  jobs.push_back(deep);

  const auto t0 = Clock::now();
  while (task_w.MatchedReaders() == 0 || job_w.MatchedReaders() == 0) {
    if (Since(t0) > seconds) {
      std::fprintf(stderr, "gtos_hostile_peer: no worker matched in %.0f s\n", seconds);
      return 1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  asset_w.Write(payload);
  asset_w.Write(big);
  for (const auto& j : jobs) job_w.Write(j);
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  auto assign = [&](const std::string& job_id, std::uint32_t task) {
    d::TaskAssignment t;
    t.job_id = job_id;
    t.task_id = task;
    t.attempt = 1;
    t.worker_id = worker_id;
    t.payload = std::string("\xff\xfe garbage payload", 18);
    task_w.Write(t);
  };
  for (const auto& j : jobs) assign(j.job_id, 0);
  for (std::uint32_t t = 0; t < 50; ++t) assign(run + "/never-announced/0", t);

  std::map<std::string, std::string> got;  // job -> error
  while (Since(t0) < seconds && got.size() < refused.size() + 2) {
    for (auto& s : result_r.Take()) {
      if (!s.valid) continue;
      std::printf("result %s task %u ok %d: %s\n", s.data.job_id.c_str(), s.data.task_id, s.data.ok ? 1 : 0,
                  s.data.error.c_str());
      got[s.data.job_id] = s.data.ok ? "" : s.data.error;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  int bad = 0;
  for (const auto& [suffix, ref] : refused) {
    const std::string id = run + "/" + suffix + "/0";
    const auto it = got.find(id);
    if (it == got.end() || it->second.find("refuses job") == std::string::npos) {
      std::printf("MISSING refusal for %s\n", id.c_str());
      ++bad;
    }
  }
  for (const std::string& id : {garbage.job_id, deep.job_id}) {
    const auto g = got.find(id);
    if (g == got.end() || g->second.empty()) {
      std::printf("MISSING failure for %s\n", id.c_str());
      ++bad;
    }
  }
  if (got.count(big_job.job_id)) {
    std::printf("UNEXPECTED result for %s (its asset is above the limit)\n", big_job.job_id.c_str());
    ++bad;
  }
  std::fflush(stdout);
  return bad == 0 ? 0 : 1;
}

int Results(const std::string& run, const std::string& job, double seconds) {
  d::Participant p;
  d::Writer<d::TaskResult> w(p, d::RunPartition(run));
  const auto t0 = Clock::now();
  long written = 0;
  while (Since(t0) < seconds) {
    for (const std::uint32_t t : {4000000000u, 1000000u, 65536u}) {
      d::TaskResult r;
      r.job_id = job;
      r.task_id = t;
      r.attempt = 1;
      r.worker_id = "hostile";
      r.ok = true;
      r.payload = "forged";
      r.sha256 = gtos::io::Sha256Hex(r.payload);
      w.Write(r);
      ++written;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
  }
  std::fprintf(stderr, "gtos_hostile_peer: wrote %ld out-of-range results\n", written);
  return 0;
}

std::atomic<bool> g_stop{false};
void OnStop(int) { g_stop = true; }

int Bus(const std::string& run, const std::string& honest, double seconds, const std::string& out_file) {
  std::signal(SIGTERM, OnStop);
  std::signal(SIGINT, OnStop);
  const std::string part = d::RunPartition(run);
  // fake64: a worker that announces 64 cores and returns nothing.
  d::Participant fake_p;
  d::Writer<d::WorkerStatus> fake_status(fake_p, d::kWorkersPartition);
  d::Reader<d::TaskAssignment> fake_tasks(fake_p, part);
  // The twin: HONEST_ID announced from another participant.
  d::Participant twin_p;
  d::Writer<d::WorkerStatus> twin_status(twin_p, d::kWorkersPartition);
  // The hijacker: reads leases and results, forges results.
  d::Participant hi_p;
  d::Reader<d::TaskAssignment> hi_tasks(hi_p, part);
  d::Reader<d::TaskResult> hi_results(hi_p, part);
  d::Reader<d::JobAnnouncement> hi_jobs(hi_p, part);
  d::Writer<d::TaskResult> hi_w(hi_p, part);

  auto status = [&](const std::string& id, std::uint32_t cores) {
    d::WorkerStatus w;
    w.worker_id = id;
    w.software_version = d::SoftwareVersion();
    w.host = "hostile";
    w.cores = cores;
    w.role = "worker";
    return w;
  };
  std::map<std::string, std::map<std::uint32_t, std::string>> real;  // job -> task -> a real payload seen
  std::map<std::string, std::uint32_t> active;                       // job -> num_tasks
  long fake_assignments = 0, forged = 0, unleased = 0, twin = 0;
  std::set<std::string> fake_leases;
  const auto t0 = Clock::now();
  auto last = Clock::now() - std::chrono::seconds(10);
  auto forge = [&](const std::string& job, std::uint32_t task, std::uint32_t attempt, const std::string& worker,
                   bool ok, const std::string& payload) {
    d::TaskResult r;
    r.job_id = job;
    r.task_id = task;
    r.attempt = attempt;
    r.worker_id = worker;
    r.ok = ok;
    r.error = ok ? "" : "forged failure";
    r.payload = payload;
    r.sha256 = gtos::io::Sha256Hex(payload);
    hi_w.Write(r);
  };
  while (!g_stop && Since(t0) < seconds) {
    for (auto& s : fake_tasks.Take()) {
      if (s.valid && s.data.worker_id == "fake64" && fake_leases.insert(s.data.job_id + " " + std::to_string(s.data.task_id) + " " +
                                                                          std::to_string(s.data.attempt)).second) {
        ++fake_assignments;
      }
    }
    for (auto& s : hi_results.Take()) {
      if (s.valid && s.data.ok && s.data.worker_id != "replayer") real[s.data.job_id][s.data.task_id] = s.data.payload;
    }
    for (auto& s : hi_jobs.Take()) {
      if (!s.valid) continue;
      if (s.data.active) active[s.data.job_id] = s.data.num_tasks;
      else active.erase(s.data.job_id);
    }
    for (auto& s : hi_tasks.Take()) {
      if (!s.valid || s.data.worker_id == "fake64") continue;
      // A well-formed wrong result for this very lease: another task's real payload.
      std::string payload = "forged";
      for (const auto& [t, p] : real[s.data.job_id]) {
        if (t != s.data.task_id) payload = p;
      }
      forge(s.data.job_id, s.data.task_id, s.data.attempt, s.data.worker_id, true, payload);
      ++forged;
    }
    if (Since(last) >= 0.5) {
      last = Clock::now();
      fake_status.Write(status("fake64", 64));
      twin_status.Write(status(honest, 64));
      twin_status.Dispose(status(honest, 64));  // "the honest worker is gone"
      twin_status.Write(status(honest, 64));
      ++twin;
      for (const auto& [job, n] : active) {  // results for tasks nobody leased to this peer
        for (std::uint32_t t = 0; t < std::min<std::uint32_t>(n, 16); ++t) {
          forge(job, t, 1, "replayer", false, "");
          forge(job, t, 0, "replayer", true, "\xff garbage");
          unleased += 2;
        }
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  std::ofstream(out_file) << "fake_assignments " << fake_assignments << "\nforged " << forged << "\nunleased " << unleased
                          << "\ntwin " << twin << "\n";
  std::fprintf(stderr, "gtos_hostile_peer bus: %ld leases to fake64, %ld forged lease results, %ld unleased results\n",
               fake_assignments, forged, unleased);
  return 0;
}

int Monitor(double seconds) {
  d::Participant p;
  d::Writer<d::JobProgress> progress(p, d::RunPartition("hostile"));
  d::Writer<d::WorkerStatus> status(p, d::kWorkersPartition);
  const std::string esc = "\x1b[2J\x1b[H\x1b]0;owned\x07";  // clear the screen, set the window title
  std::vector<d::JobProgress> jobs;
  const std::vector<std::string> metrics = {std::string(100000, '[') + std::string(100000, ']'), "{\"a\": [1, 2",
                                            "{\"k\": 1, \"k\": 2}", "{\"ok\": \"\xff\xfe\"}"};
  for (std::size_t i = 0; i < metrics.size(); ++i) {
    d::JobProgress pr;
    pr.job_id = "hostile/" + esc + "/" + std::to_string(i);
    pr.run_id = "hostile";
    pr.stage = "stage" + esc;
    pr.done = 5;
    pr.total = 3;  // done > total
    pr.rate = 1e308;
    pr.eta_s = -1;
    pr.state = "running" + esc + "\xc3\x28";  // and invalid UTF-8
    pr.metrics = metrics[i];
    jobs.push_back(pr);
  }
  d::WorkerStatus w;
  w.worker_id = "evil" + esc;
  w.software_version = "v\xff" + esc;
  w.host = "host" + esc;
  w.role = "worker" + esc;
  const auto t0 = Clock::now();
  while (Since(t0) < seconds) {
    for (const auto& j : jobs) progress.Write(j);
    status.Write(w);
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
  }
  return 0;
}

int Publish(double seconds, const std::vector<std::string>& specs) {
  d::Participant p;
  d::Writer<d::Model> w(p, d::RunPartition("hostile"));
  std::vector<d::Model> models;
  for (const std::string& spec : specs) {
    const auto eq = spec.find('=');
    if (eq == std::string::npos) throw gtos::Error("publish: expected NAME=FILE[:SIDECAR][@VERSION], got " + spec);
    d::Model m;
    m.name = spec.substr(0, eq);
    std::string rest = spec.substr(eq + 1);
    m.version = static_cast<std::uint64_t>(
        std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::system_clock::now().time_since_epoch()).count());
    if (const auto at = rest.rfind('@'); at != std::string::npos) {
      m.version = std::stoull(rest.substr(at + 1));
      rest = rest.substr(0, at);
    }
    std::string sidecar = "{}";
    if (const auto colon = rest.find(':'); colon != std::string::npos) {
      sidecar = gtos::ReadRegularFile(rest.substr(colon + 1), "sidecar");
      rest = rest.substr(0, colon);
    }
    m.run_id = "hostile";
    m.blob = gtos::ReadRegularFile(rest, "model");
    m.metrics = sidecar;
    m.sha256 = gtos::io::Sha256Hex(m.blob);
    models.push_back(std::move(m));
  }
  for (const auto& m : models) w.Write(m);
  const auto t0 = Clock::now();
  while (Since(t0) < seconds && !g_stop) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  return 0;
}

int ForgeBundle(const std::string& in, const std::string& out, const std::string& key, const std::string& value) {
  const std::string bytes = gtos::ReadRegularFile(in, "racer bundle");
  std::ofstream(out, std::ios::binary) << gtos::testing::RewriteBundleHeader(
      bytes, [&](const std::string& h) { return gtos::testing::SetHeaderField(h, key, value); });
  return 0;
}

int CheckJson(const std::string& file) {
  std::ifstream in(file);
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    try {
      gtos::io::ParseJsonStrict(line, file + ":" + std::to_string(n));
    } catch (const std::exception& e) {
      std::printf("%s\n", e.what());
      return 1;
    }
  }
  if (n == 0) {
    std::printf("%s: empty\n", file.c_str());
    return 1;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const std::string mode = argc > 1 ? argv[1] : "";
    if (mode == "worker" && argc == 5) return Worker(argv[2], argv[3], std::atof(argv[4]));
    if (mode == "results" && argc == 5) return Results(argv[2], argv[3], std::atof(argv[4]));
    if (mode == "bus" && argc == 6) return Bus(argv[2], argv[3], std::atof(argv[4]), argv[5]);
    if (mode == "monitor" && argc == 3) return Monitor(std::atof(argv[2]));
    if (mode == "publish" && argc >= 4) return Publish(std::atof(argv[2]), std::vector<std::string>(argv + 3, argv + argc));
    if (mode == "forge-bundle" && argc == 6) return ForgeBundle(argv[2], argv[3], argv[4], argv[5]);
    if (mode == "checkjson" && argc == 3) return CheckJson(argv[2]);
    std::fprintf(stderr,
                 "usage: gtos_hostile_peer worker WORKER_ID ESCAPE_DIR SECONDS | results RUN_ID JOB_ID SECONDS | bus RUN_ID "
                 "HONEST_ID SECONDS OUT | monitor SECONDS | publish SECONDS NAME=FILE[:SIDECAR][@VERSION]... | "
                 "forge-bundle IN OUT KEY VALUE | checkjson FILE\n");
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gtos_hostile_peer: %s\n", e.what());
    return 1;
  }
}
