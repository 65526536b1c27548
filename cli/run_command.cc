// `gtos run`: the embedded default (docs/processes.md#the-embedded-default) — the whole offline
// pipeline on this machine as
// separate processes on loopback DDS: N gtos-worker processes, one gtos-trainer --watch and a
// gtos-coordinator (--executor dds) that drives the stages; when it finishes, the others are
// stopped (SIGTERM, then SIGKILL after 10 s). Their logs go to RUN_DIR/logs/.
//
// A worker or the trainer that dies while the pipeline runs (kill -9, out of memory) is started
// again with the same arguments (its log appended), at most 10 times each; the coordinator
// notices the lost process and leases its task to the new one.
// Lifetime: SIGINT/SIGTERM/SIGHUP to `gtos run` are forwarded to the coordinator, then the
// workers and the trainer are stopped and waited for; every child is started with --parent-pid
// and ends by itself if `gtos run` dies (even by SIGKILL: PR_SET_PDEATHSIG).
// Privacy: the run is private unless --join is given. Its workers and trainer serve only this
// run's id (--run-id, the coordinator's default id for this config and run directory), so two
// `gtos run` on one machine never lease each other's workers, and the first to finish stops
// only its own.
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "common/config/run_config.h"
#include "common/core/error.h"
#include "common/core/install_dirs.h"
#include "cli/commands.h"

extern char** environ;

namespace gtos::cli {
namespace fs = std::filesystem;
namespace {

struct RunArgs {
  std::string preset = "quick", config, run_dir, stages, deploy = DefaultDeployDir().string();
  int workers = 2, worker_threads = 1, train_threads = 2;
  bool quiet = false, join = false, serve = false;
};

volatile sig_atomic_t g_signal = 0;
void OnSignal(int s) { g_signal = s; }

// SIGINT/SIGTERM/SIGHUP interrupt waitpid (no SA_RESTART) and are remembered; the children get
// the default dispositions back at exec.
void InstallForwarding() {
  struct sigaction sa{};
  sa.sa_handler = OnSignal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;
  for (int s : {SIGINT, SIGTERM, SIGHUP}) sigaction(s, &sa, nullptr);
}

fs::path SelfDir() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::path(".") : exe.parent_path();
}

pid_t Spawn(const std::vector<std::string>& argv, const fs::path& log, bool append = false) {
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  if (!log.empty()) {
    posix_spawn_file_actions_addopen(&fa, STDOUT_FILENO, log.c_str(),
                                     O_WRONLY | O_CREAT | (append ? O_APPEND : O_TRUNC), 0644);
    posix_spawn_file_actions_adddup2(&fa, STDOUT_FILENO, STDERR_FILENO);
  }
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, args[0], &fa, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) throw Error("cannot start " + argv[0] + ": " + std::strerror(rc));
  return pid;
}

// A worker or the trainer this command started: how to start it again when it dies.
struct Helper {
  std::string name;  // "worker 1", "the trainer"
  std::vector<std::string> argv;
  fs::path log;
  pid_t pid = 0;
  int restarts = 0;
};
constexpr int kMaxRestarts = 10;

std::string ExitText(int status) {
  if (WIFSIGNALED(status)) return std::string("was killed by ") + strsignal(WTERMSIG(status));
  return "exited with " + std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1);
}

// Restarts every helper that died (the coordinator leases its tasks again: a worker or trainer
// lost while holding one); false when one died kMaxRestarts times (a crash loop: stop the run).
bool Supervise(std::vector<Helper>* helpers) {
  for (Helper& h : *helpers) {
    int status = 0;
    if (h.pid <= 0 || waitpid(h.pid, &status, WNOHANG) != h.pid) continue;
    if (h.restarts >= kMaxRestarts) {
      std::fprintf(stderr, "gtos run: %s %s, the %d-th time; stopping the run (see %s)\n", h.name.c_str(),
                   ExitText(status).c_str(), h.restarts + 1, h.log.c_str());
      h.pid = 0;
      return false;
    }
    ++h.restarts;
    std::fprintf(stderr, "gtos run: %s (pid %d) %s; starting it again (restart %d of at most %d; log %s)\n",
                 h.name.c_str(), static_cast<int>(h.pid), ExitText(status).c_str(), h.restarts, kMaxRestarts,
                 h.log.c_str());
    h.pid = Spawn(h.argv, h.log, /*append=*/true);
  }
  return true;
}

std::vector<pid_t> Pids(const std::vector<Helper>& helpers) {
  std::vector<pid_t> out;
  for (const Helper& h : helpers) {
    if (h.pid > 0) out.push_back(h.pid);
  }
  return out;
}

void StopAll(const std::vector<pid_t>& pids) {
  for (pid_t p : pids) kill(p, SIGTERM);  // workers and the trainer stop cleanly on SIGTERM
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<bool> done(pids.size(), false);
  for (;;) {
    bool all = true;
    for (std::size_t i = 0; i < pids.size(); ++i) {
      if (!done[i]) done[i] = waitpid(pids[i], nullptr, WNOHANG) == pids[i];
      all = all && done[i];
    }
    if (all) return;
    if (std::chrono::steady_clock::now() - t0 > std::chrono::seconds(10)) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  for (std::size_t i = 0; i < pids.size(); ++i) {
    if (!done[i]) {
      kill(pids[i], SIGKILL);
      waitpid(pids[i], nullptr, 0);
    }
  }
}

int RunPipeline(const RunArgs& a) {
  const fs::path bin = SelfDir();
  for (const char* b : {"gtos-coordinator", "gtos-worker", "gtos-trainer"}) {
    if (!fs::exists(bin / b)) throw Error((bin / b).string() + ": not found (build every target: ninja -C build)");
  }
  const fs::path config = a.config.empty() ? fs::path(a.deploy) / "presets" / (a.preset + ".yaml") : fs::path(a.config);
  std::error_code ec;
  if (!fs::exists(config, ec)) {
    throw Error(config.string() + ": no such config (--preset names a file in " + a.deploy + "/presets/, or give --config)");
  }
  // Checked here, before anything starts: a regular file (a directory is refused), strict YAML,
  // in range, within the memory budget. The coordinator reads it again.
  const config::RunConfig cfg = config::LoadConfig(config);
  const std::string run_dir = a.run_dir.empty() ? "runs/" + (a.config.empty() ? a.preset : config.stem().string()) : a.run_dir;
  const std::string run_id = config::DefaultRunId(cfg, run_dir);
  fs::create_directories(fs::path(run_dir) / "logs", ec);
  if (ec) throw Error(run_dir + ": cannot create the run directory's logs/ (" + ec.message() + ")");
  if (std::getenv("CYCLONEDDS_URI") == nullptr) {
    const std::string uri = "file://" + fs::absolute(fs::path(a.deploy) / "dds" / "loopback.xml").string();
    setenv("CYCLONEDDS_URI", uri.c_str(), 1);
  }
  const char* domain = std::getenv("GTOS_DDS_DOMAIN");
  std::fprintf(stderr, "gtos run: %s -> %s with %d worker process(es) and a trainer on DDS domain %s (CYCLONEDDS_URI=%s), "
               "run %s (%s); logs in %s/logs\n", config.c_str(), run_dir.c_str(), a.workers, domain ? domain : "default",
               std::getenv("CYCLONEDDS_URI"), run_id.c_str(),
               a.join ? "its workers serve every run on the bus" : "private: its workers serve only this run",
               run_dir.c_str());
  InstallForwarding();
  const std::string parent = std::to_string(getpid());
  std::vector<Helper> helpers;
  auto stopped_by_signal = [&]() {
    const int sig = g_signal;
    std::fprintf(stderr, "gtos run: %s: stopping the coordinator, the workers and the trainer\n", strsignal(sig));
    StopAll(Pids(helpers));
    return 128 + sig;
  };
  try {
    for (int i = 0; i < a.workers && g_signal == 0; ++i) {
      std::vector<std::string> w = {(bin / "gtos-worker").string(), "--threads", std::to_string(a.worker_threads), "--id",
                                    "local-" + parent + "-w" + std::to_string(i + 1), "--parent-pid", parent};
      if (!a.join) w.insert(w.end(), {"--run-id", run_id});
      Helper h{"worker " + std::to_string(i + 1), w, fs::path(run_dir) / "logs" / ("worker-" + std::to_string(i + 1) + ".log")};
      h.pid = Spawn(h.argv, h.log);
      helpers.push_back(std::move(h));
    }
    if (g_signal != 0) return stopped_by_signal();
    std::vector<std::string> t = {(bin / "gtos-trainer").string(), "--watch", "--threads", std::to_string(a.train_threads),
                                  "--id", "local-" + parent + "-trainer", "--parent-pid", parent};
    if (!a.join) t.insert(t.end(), {"--run-id", run_id});
    {
      Helper h{"the trainer", t, fs::path(run_dir) / "logs" / "trainer.log"};
      h.pid = Spawn(h.argv, h.log);
      helpers.push_back(std::move(h));
    }
    std::vector<std::string> cargs = {(bin / "gtos-coordinator").string(), "run", "--config", config.string(),
                                      "--run-dir", run_dir, "--executor", "dds", "--run-id", run_id,
                                      "--deploy-dir", a.deploy, "--train-threads", std::to_string(a.train_threads),
                                      "--parent-pid", parent};
    if (!a.stages.empty()) cargs.insert(cargs.end(), {"--stages", a.stages});
    if (a.quiet) cargs.push_back("--quiet");
    if (g_signal != 0) return stopped_by_signal();
    const pid_t c = Spawn(cargs, {});
    int status = 0;
    int forwarded = 0;
    bool crash_loop = false;
    for (;;) {  // polled: a signal between a check and a blocking wait would never be forwarded
      if (g_signal != 0 && forwarded != g_signal) {  // forward each new signal once
        forwarded = g_signal;
        std::fprintf(stderr, "gtos run: %s: forwarding it to the coordinator\n", strsignal(forwarded));
        kill(c, forwarded);
      }
      const pid_t r = waitpid(c, &status, WNOHANG);
      if (r == c || (r < 0 && errno != EINTR)) break;
      // A worker or the trainer killed (kill -9, out of memory) is started again: the coordinator
      // leases its tasks to the new process, and the run goes on.
      if (g_signal == 0 && !crash_loop && !Supervise(&helpers)) {
        crash_loop = true;
        kill(c, SIGTERM);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    if (g_signal != 0) return stopped_by_signal();
    const int rc0 = crash_loop ? 1 : WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    if (a.serve && rc0 == 0) {
      // The workers are done; the trainer keeps the run's models on the bus (gtos_model, the
      // last version of each name kept for late readers) until SIGINT/SIGTERM.
      std::vector<Helper> workers(helpers.begin(), helpers.end() - 1);
      StopAll(Pids(workers));
      helpers.erase(helpers.begin(), helpers.end() - 1);
      std::fprintf(stderr, "gtos run: pipeline done; the trainer serves run %s's models on the bus (regret_mlp, racer: "
                   "gtos race --pull racer ...) until Ctrl-C\n", run_id.c_str());
      while (g_signal == 0) std::this_thread::sleep_for(std::chrono::milliseconds(100));
      std::fprintf(stderr, "gtos run: %s: stopping the trainer\n", strsignal(g_signal));
      StopAll(Pids(helpers));
      return 0;
    }
    StopAll(Pids(helpers));
    const int rc = rc0;
    std::fprintf(stderr, "gtos run: coordinator exited with %d; workers and trainer stopped\n", rc);
    return rc;
  } catch (...) {
    StopAll(Pids(helpers));
    throw;
  }
}

}  // namespace

std::function<int()> RegisterRun(CLI::App* app) {
  auto a = std::make_shared<RunArgs>();
  app->add_option("--preset", a->preset, "A config in deploy/presets/ (quick, medium, paper)")->capture_default_str();
  app->add_option("--config", a->config, "A config file instead of a preset");
  app->add_option("--run-dir", a->run_dir, "Run directory (default runs/<preset>)");
  app->add_option("--stages", a->stages, "Stages, in order (default: the coordinator's, every stage)");
  app->add_option("--workers", a->workers, "Worker processes")->capture_default_str()->check(CLI::Range(1, 64));
  app->add_option("--worker-threads", a->worker_threads, "Threads per worker process")->capture_default_str()->check(CLI::Range(1, 256));
  app->add_option("--train-threads", a->train_threads, "Threads of the trainer (the model does not depend on them)")
      ->capture_default_str()
      ->check(CLI::Range(1, 64));
  app->add_option("--deploy-dir", a->deploy, "Shipped tracks, presets and DDS configs")->capture_default_str();
  app->add_flag("--quiet", a->quiet, "No progress output from the coordinator");
  app->add_flag("--serve", a->serve, "After the pipeline, keep the trainer publishing the run's models (the regret "
                "model and the racer bundle) on the bus for race clients until Ctrl-C");
  app->add_flag("--join", a->join, "Join a cluster: the workers and trainer started here serve every run on the bus "
                "(default: only this run, so that two gtos run on one machine never share workers)");
  return [a] { return RunPipeline(*a); };
}

}  // namespace gtos::cli
