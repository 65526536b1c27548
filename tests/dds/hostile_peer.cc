// Test tool: an uncredentialed participant on the bus that behaves as a hostile peer would
// (tests/dds/hostile_test.sh).
//
//   gtos_hostile_peer worker WORKER_ID ESCAPE_DIR SECONDS
//     announces jobs whose asset names try to leave the worker's job folder (../ chains to
//     ESCAPE_DIR/escape-rel, the absolute ESCAPE_DIR/escape-abs, backslashes, empty and control
//     names, duplicates, a non-hex asset id), publishes their assets, an asset above the worker's
//     size limit for a job with a valid name, a job of a real kind with a garbage spec, and
//     tasks for a job that is never announced; assigns a task of each job to WORKER_ID and
//     waits for the results. Prints one line per result; exit 0 when every refused job came
//     back refused and the garbage job came back failed, 1 otherwise.
//   gtos_hostile_peer results RUN_ID JOB_ID SECONDS
//     publishes well-formed results (valid SHA-256) with out-of-range task ids for JOB_ID,
//     twice a second: a coordinator must reject them and go on.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include "common/dds/dds.h"
#include "common/io/sha256.h"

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
  jobs.push_back(big_job);
  jobs.push_back(garbage);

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
  while (Since(t0) < seconds && got.size() < refused.size() + 1) {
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
  const auto g = got.find(garbage.job_id);
  if (g == got.end() || g->second.empty()) {
    std::printf("MISSING failure for %s\n", garbage.job_id.c_str());
    ++bad;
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

}  // namespace

int main(int argc, char** argv) {
  try {
    const std::string mode = argc > 1 ? argv[1] : "";
    if (mode == "worker" && argc == 5) return Worker(argv[2], argv[3], std::atof(argv[4]));
    if (mode == "results" && argc == 5) return Results(argv[2], argv[3], std::atof(argv[4]));
    std::fprintf(stderr,
                 "usage: gtos_hostile_peer worker WORKER_ID ESCAPE_DIR SECONDS | results RUN_ID JOB_ID SECONDS\n");
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gtos_hostile_peer: %s\n", e.what());
    return 1;
  }
}
