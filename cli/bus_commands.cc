// `gtos pull-model` and `gtos monitor`: small clients of the DDS bus
// (docs/processes.md#the-model-topic-and-the-race-client).
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <map>
#include <thread>

#include <nlohmann/json.hpp>

#include "common/core/error.h"
#include "common/dds/dds.h"
#include "common/dds/model_topic.h"
#include "common/io/atomic_file.h"
#include "common/io/json_file.h"
#include "common/io/safe_path.h"
#include "common/objective/racer_bundle.h"
#include "common/core/cli_checks.h"
#include "cli/commands.h"
#include "cli/outputs.h"
#include "cli/pull.h"

namespace gtos::cli {
namespace {

int RunPull(const PullSpec& spec, const std::string& out, bool json) {
  CheckOutputs({{"--out", out}, {"--out (its .json)", out + ".json"}}, {});
  if (std::filesystem::path(out).filename().empty()) throw Error(out + ": --out needs a file name");
  const dds::Model m = PullChecked(spec);  // checked as its loader checks a file, before anything is written
  const bool racer = m.blob.compare(0, 8, std::string(objective::kRacerMagic, 8)) == 0;
  io::WriteFileAtomic(out, m.blob);
  io::WriteFileAtomic(out + ".json", m.metrics.empty() ? std::string("{}\n") : m.metrics + "\n");
  const nlohmann::json j = {{"name", m.name},     {"version", m.version}, {"run_id", m.run_id},
                            {"bytes", m.blob.size()}, {"sha256", m.sha256}, {"verified", true},
                            {"kind", racer ? "racer bundle" : "regret model"}, {"out", out}};
  if (json) {
    std::printf("%s\n", j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace).c_str());
  } else {
    std::fprintf(stderr, "gtos pull-model: %s version %llu of run %s (%zu bytes, SHA-256 %s, checked as a %s) -> %s\n",
                 io::PrintableName(m.name).c_str(), static_cast<unsigned long long>(m.version),
                 io::PrintableName(m.run_id).c_str(), m.blob.size(), m.sha256.substr(0, 16).c_str(),
                 racer ? "racer bundle" : "regret model file", out.c_str());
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

// A peer's text (ids, hosts, states) for the terminal: control bytes (escape sequences that clear
// the screen or set the window title) and non-ASCII shown as \xHH, cut to `width` characters.
std::string Show(const std::string& s, std::size_t width) {
  std::string out = io::PrintableName(s);
  if (out.size() > width) out = out.substr(0, width - 3) + "...";
  return out;
}

int RunMonitor(const MonitorArgs& a) {
  dds::Participant p;
  dds::Reader<dds::JobProgress> progress(p, a.run.empty() ? std::string(dds::kAllRunsPartition) : dds::RunPartition(a.run));
  dds::Reader<dds::WorkerStatus> workers(p, dds::kWorkersPartition);
  std::map<std::string, dds::JobProgress> jobs;
  std::map<std::string, dds::WorkerStatus> alive;
  constexpr std::size_t kMaxShown = 1000;  // a peer announcing a flood of ids does not grow these without bound
  std::size_t hidden = 0;
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  const bool tty = isatty(STDOUT_FILENO) != 0 && !a.once && !a.json;
  bool said_nobody = false;
  for (;;) {
    std::this_thread::sleep_for(std::chrono::milliseconds(a.once ? static_cast<int>(a.wait_s * 1000) : 1000));
    for (auto& s : progress.Take()) {
      if (!s.valid) continue;
      if (jobs.size() >= kMaxShown && !jobs.count(s.data.job_id)) {
        ++hidden;
        continue;
      }
      jobs[s.data.job_id] = std::move(s.data);
    }
    for (auto& s : workers.Take()) {
      if (s.valid && s.alive) {
        if (alive.size() >= kMaxShown && !alive.count(s.data.worker_id)) {
          ++hidden;
          continue;
        }
        alive[s.data.worker_id] = std::move(s.data);
      } else {
        alive.erase(s.data.worker_id);
      }
    }
    if (a.json) {
      nlohmann::json j = {{"jobs", nlohmann::json::array()}, {"workers", nlohmann::json::array()}};
      for (const auto& [id, pr] : jobs) {
        nlohmann::json metrics = nlohmann::json::object();
        std::string metrics_error;
        if (!pr.metrics.empty()) {
          try {  // the bus's JSON is parsed as a file is: depth-limited, no key twice
            metrics = io::ParseJsonStrict(pr.metrics, "metrics");
          } catch (const Error& e) {
            metrics = nullptr;
            metrics_error = e.what();
          }
        }
        nlohmann::json row = {{"job_id", id}, {"run_id", pr.run_id}, {"stage", pr.stage}, {"done", pr.done},
                              {"total", pr.total}, {"rate", pr.rate}, {"eta_s", pr.eta_s}, {"state", pr.state},
                              {"metrics", metrics}};
        if (!metrics_error.empty()) row["metrics_error"] = metrics_error;
        j["jobs"].push_back(std::move(row));
      }
      for (const auto& [id, w] : alive) {
        j["workers"].push_back({{"worker_id", id}, {"role", w.role}, {"host", w.host}, {"cores", w.cores},
                                {"busy", w.busy}, {"tasks_done", w.tasks_done}, {"version", w.software_version}});
      }
      if (hidden > 0) j["hidden"] = hidden;
      // Invalid UTF-8 from a peer becomes U+FFFD: the output is always valid JSON.
      std::printf("%s\n", j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace).c_str());
    } else {
      if (tty) std::printf("\033[2J\033[H");
      std::printf("jobs (%zu)\n", jobs.size());
      for (const auto& [id, pr] : jobs) {
        const double f = pr.total > 0 ? std::min(1.0, static_cast<double>(pr.done) / pr.total) : 0.0;
        std::printf("  %-44s %s %6u/%-6u %7.2f tasks/s  ETA %6.0f s  %s\n", Show(id, 64).c_str(), Bar(f, 30).c_str(), pr.done,
                    pr.total, pr.rate, pr.eta_s < 0 ? 0.0 : pr.eta_s, Show(pr.state, 120).c_str());
      }
      std::printf("workers (%zu)\n", alive.size());
      for (const auto& [id, w] : alive) {
        std::printf("  %-28s %-8s host %-16s cores %2u busy %2u done %8llu  build %s\n", Show(id, 48).c_str(),
                    Show(w.role, 16).c_str(), Show(w.host, 48).c_str(), w.cores, w.busy,
                    static_cast<unsigned long long>(w.tasks_done), Show(w.software_version, 48).c_str());
      }
      if (hidden > 0) std::printf("(%zu more job or worker ids not shown)\n", hidden);
    }
    std::fflush(stdout);
    if (jobs.empty() && alive.empty() && !said_nobody) {
      said_nobody = true;
      std::fprintf(stderr, "gtos monitor: no job and no worker seen yet; listening on %s and %s\n",
                   p.Listening(a.run.empty() ? std::string(dds::kAllRunsPartition) : dds::RunPartition(a.run)).c_str(),
                   dds::kWorkersPartition);
    }
    if (a.once) return 0;
    if (a.seconds > 0 && std::chrono::duration<double>(Clock::now() - t0).count() >= a.seconds) return 0;
  }
}

}  // namespace

std::function<int()> RegisterPullModel(CLI::App* app) {
  struct Args {
    PullSpec spec;
    std::string out;
    bool json = false;
  };
  auto a = std::make_shared<Args>();
  a->spec.name = "regret_mlp";
  app->add_option("--name", a->spec.name, "Model name (the trainer publishes 'regret_mlp' and 'racer')")->capture_default_str();
  app->add_option("--out", a->out, "Where to write the model file (its metrics go to FILE.json)")->required();
  app->add_option("--run", a->spec.run, "Only this run's partition (default: any run)");
  app->add_option("--sha256", a->spec.sha256, "Accept only the file of this SHA-256 (sha256sum of the run's model file)");
  app->add_option("--timeout", a->spec.timeout_s, "Seconds to wait for the model")->capture_default_str()->check(cli::PullTimeout());
  app->add_flag("--json", a->json, "Print what was pulled as JSON on stdout");
  return [a] { return RunPull(a->spec, a->out, a->json); };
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
