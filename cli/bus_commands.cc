// `gtos pull-model` and `gtos monitor`: small clients of the DDS bus
// (docs/processes.md#the-model-topic-and-the-race-client).
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <map>
#include <thread>

#include <nlohmann/json.hpp>

#include "common/core/error.h"
#include "common/dds/dds.h"
#include "common/dds/model_topic.h"
#include "common/io/atomic_file.h"
#include "common/core/cli_checks.h"
#include "cli/commands.h"
#include "cli/outputs.h"

namespace gtos::cli {
namespace {

struct PullArgs {
  std::string name = "regret_mlp", out, run;
  double timeout_s = 30.0;
  bool json = false;
};

int RunPull(const PullArgs& a) {
  CheckOutputs({{"--out", a.out}, {"--out (its .json)", a.out + ".json"}}, {});
  if (std::filesystem::path(a.out).filename().empty()) throw Error(a.out + ": --out needs a file name");
  dds::Participant p;
  const dds::Model m = dds::PullModel(&p, a.name, a.run, a.timeout_s);
  io::WriteFileAtomic(a.out, m.blob);
  io::WriteFileAtomic(a.out + ".json", m.metrics.empty() ? std::string("{}\n") : m.metrics + "\n");
  const nlohmann::json j = {{"name", m.name},     {"version", m.version}, {"run_id", m.run_id},
                            {"bytes", m.blob.size()}, {"sha256", m.sha256}, {"verified", true},
                            {"out", a.out}};
  if (a.json) {
    std::printf("%s\n", j.dump(2).c_str());
  } else {
    std::fprintf(stderr, "gtos pull-model: %s version %llu of run %s (%zu bytes, SHA-256 %s verified) -> %s\n",
                 m.name.c_str(), static_cast<unsigned long long>(m.version), m.run_id.c_str(), m.blob.size(),
                 m.sha256.substr(0, 16).c_str(), a.out.c_str());
  }
  return 0;
}

struct MonitorArgs {
  std::string run;
  double seconds = 0.0;  // 0: until interrupted
  bool once = false, json = false;
  double wait_s = 2.0;
};

std::string Bar(double frac, int width) {
  const int n = static_cast<int>(frac * width + 0.5);
  std::string s = "[";
  for (int i = 0; i < width; ++i) s += i < n ? '#' : '.';
  return s + "]";
}

int RunMonitor(const MonitorArgs& a) {
  dds::Participant p;
  dds::Reader<dds::JobProgress> progress(p, a.run.empty() ? std::string(dds::kAllRunsPartition) : dds::RunPartition(a.run));
  dds::Reader<dds::WorkerStatus> workers(p, dds::kWorkersPartition);
  std::map<std::string, dds::JobProgress> jobs;
  std::map<std::string, dds::WorkerStatus> alive;
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  const bool tty = isatty(STDOUT_FILENO) != 0 && !a.once && !a.json;
  for (;;) {
    std::this_thread::sleep_for(std::chrono::milliseconds(a.once ? static_cast<int>(a.wait_s * 1000) : 1000));
    for (auto& s : progress.Take()) {
      if (s.valid) jobs[s.data.job_id] = s.data;
    }
    for (auto& s : workers.Take()) {
      if (s.valid && s.alive) alive[s.data.worker_id] = s.data;
      else alive.erase(s.data.worker_id);
    }
    if (a.json) {
      nlohmann::json j = {{"jobs", nlohmann::json::array()}, {"workers", nlohmann::json::array()}};
      for (const auto& [id, pr] : jobs) {
        j["jobs"].push_back({{"job_id", id}, {"run_id", pr.run_id}, {"stage", pr.stage}, {"done", pr.done},
                             {"total", pr.total}, {"rate", pr.rate}, {"eta_s", pr.eta_s}, {"state", pr.state},
                             {"metrics", nlohmann::json::parse(pr.metrics.empty() ? "{}" : pr.metrics, nullptr, false)}});
      }
      for (const auto& [id, w] : alive) {
        j["workers"].push_back({{"worker_id", id}, {"role", w.role}, {"host", w.host}, {"cores", w.cores},
                                {"busy", w.busy}, {"tasks_done", w.tasks_done}, {"version", w.software_version}});
      }
      std::printf("%s\n", j.dump().c_str());
    } else {
      if (tty) std::printf("\033[2J\033[H");
      std::printf("jobs (%zu)\n", jobs.size());
      for (const auto& [id, pr] : jobs) {
        const double f = pr.total > 0 ? static_cast<double>(pr.done) / pr.total : 0.0;
        std::printf("  %-44s %s %6u/%-6u %7.2f tasks/s  ETA %6.0f s  %s\n", id.c_str(), Bar(f, 30).c_str(), pr.done,
                    pr.total, pr.rate, pr.eta_s < 0 ? 0.0 : pr.eta_s, pr.state.c_str());
      }
      std::printf("workers (%zu)\n", alive.size());
      for (const auto& [id, w] : alive) {
        std::printf("  %-28s %-8s host %-16s cores %2u busy %2u done %8llu  build %s\n", id.c_str(), w.role.c_str(),
                    w.host.c_str(), w.cores, w.busy, static_cast<unsigned long long>(w.tasks_done),
                    w.software_version.c_str());
      }
    }
    std::fflush(stdout);
    if (a.once) return 0;
    if (a.seconds > 0 && std::chrono::duration<double>(Clock::now() - t0).count() >= a.seconds) return 0;
  }
}

}  // namespace

std::function<int()> RegisterPullModel(CLI::App* app) {
  auto a = std::make_shared<PullArgs>();
  app->add_option("--name", a->name, "Model name")->capture_default_str();
  app->add_option("--out", a->out, "Where to write the model file (its metrics go to FILE.json)")->required();
  app->add_option("--run", a->run, "Only this run's partition (default: any run)");
  app->add_option("--timeout", a->timeout_s, "Seconds to wait for the model")->capture_default_str()->check(cli::FiniteRange(0.01, 86400.0));
  app->add_flag("--json", a->json, "Print what was pulled as JSON on stdout");
  return [a] { return RunPull(*a); };
}

std::function<int()> RegisterMonitor(CLI::App* app) {
  auto a = std::make_shared<MonitorArgs>();
  app->add_option("--run", a->run, "Only this run (default: every run on the bus)");
  app->add_option("--seconds", a->seconds, "Stop after this long (default: until Ctrl-C)")->check(cli::FiniteRange(0.0, 1e7));
  app->add_flag("--once", a->once, "Listen for --wait seconds, print one snapshot and exit");
  app->add_option("--wait", a->wait_s, "With --once: seconds to listen")->capture_default_str()->check(cli::FiniteRange(0.01, 86400.0));
  app->add_flag("--json", a->json, "One JSON object per refresh on stdout");
  return [a] { return RunMonitor(*a); };
}

}  // namespace gtos::cli
