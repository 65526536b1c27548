// Test tool: a participant that tries to inject results into a run. It publishes TASK_FAILED
// results (well-formed, with a valid SHA-256) for tasks 0..N-1 of a job, twice a second, for a
// while. A coordinator that accepted them would log "failed on forger" and, with
// --max-failures 0, fail the job; with DDS Security on, a participant without valid
// credentials must not get them through (tests/dds/pipeline_test.sh, scenario secure).
// usage: gtos_forge_results JOB_ID SECONDS [N]
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>

#include "common/dds/dds.h"

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: gtos_forge_results JOB_ID SECONDS [N]\n");
    return 2;
  }
  const std::string job = argv[1];
  const double seconds = std::atof(argv[2]);
  const int n = argc > 3 ? std::atoi(argv[3]) : 10;
  try {
    gtos::dds::Participant p;
    gtos::dds::Writer<gtos::dds::TaskResult> w(p, gtos::dds::RunPartition(job.substr(0, job.find('/'))));
    const auto t0 = std::chrono::steady_clock::now();
    long written = 0;
    while (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() < seconds) {
      for (int t = 0; t < n; ++t) {
        gtos::dds::TaskResult r;
        r.job_id = job;
        r.task_id = static_cast<std::uint32_t>(t);
        r.attempt = 1;
        r.worker_id = "forger";
        r.ok = false;
        r.error = "forged result";
        r.sha256 = "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855";  // of ""
        w.Write(r);
        ++written;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(500));
    }
    std::fprintf(stderr, "gtos_forge_results: wrote %ld forged results (%d matched readers at the end)\n", written,
                 w.MatchedReaders());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gtos_forge_results: %s\n", e.what());
    return 1;
  }
  return 0;
}
