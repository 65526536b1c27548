// gtos-trainer ppo / ppo-eval: see ppo_command.h and trainer/README.md.
//
// Outputs of `ppo` in --out: policy.gtospol (common/rl/policy_file.h), summary.json (config,
// steps/s, final returns, the evaluation), returns.png (episodic return and its moving average
// of 10 over env steps), episodes.csv, iterations.csv.
#include "trainer/ppo_command.h"

#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "common/core/cli_checks.h"
#include "common/core/error.h"
#include "common/io/atomic_file.h"
#include "common/rl/cartpole.h"
#include "common/rl/evaluate.h"
#include "common/rl/policy_file.h"
#include "common/rl/ppo.h"
#include "common/rl/racing_env.h"
#include "common/viz/plot.h"

namespace gtos::trainer {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

double MeanOfLast(const std::vector<rl::EpisodeRecord>& e, std::size_t n) {
  if (e.empty()) return std::nan("");
  const std::size_t k = std::min(n, e.size());
  double s = 0.0;
  for (std::size_t i = e.size() - k; i < e.size(); ++i) s += e[i].ret;
  return s / static_cast<double>(k);
}

std::string Duration(double s) {
  char buf[32];
  if (s >= 3600) {
    std::snprintf(buf, sizeof(buf), "%dh%02dm", static_cast<int>(s / 3600), static_cast<int>(std::fmod(s, 3600) / 60));
  } else {
    std::snprintf(buf, sizeof(buf), "%dm%02ds", static_cast<int>(s / 60), static_cast<int>(std::fmod(s, 60)));
  }
  return buf;
}

// A progress bar on stderr: redrawn in place on a terminal, a line per 5 % otherwise.
class Progress {
 public:
  explicit Progress(bool on) : on_(on), tty_(::isatty(2) == 1) {}
  void Update(std::int64_t step, std::int64_t total, double elapsed, double ret20) {
    if (!on_) return;
    const double frac = total > 0 ? static_cast<double>(step) / static_cast<double>(total) : 1.0;
    const int pct = static_cast<int>(frac * 100.0);
    if (!tty_ && pct < next_pct_ && step < total) return;
    next_pct_ = (pct / 5 + 1) * 5;
    constexpr int kWidth = 30;
    const int fill = static_cast<int>(frac * kWidth);
    std::string bar(static_cast<std::size_t>(fill), '#');
    bar.resize(kWidth, '.');
    const double sps = elapsed > 0 ? static_cast<double>(step) / elapsed : 0.0;
    const double eta = sps > 0 ? static_cast<double>(total - step) / sps : 0.0;
    std::fprintf(stderr, "%sppo [%s] %3d%% %lld/%lld steps  %.0f steps/s  return(last 20) %.2f  ETA %s%s", tty_ ? "\r" : "",
                 bar.c_str(), pct, static_cast<long long>(step), static_cast<long long>(total), sps, ret20,
                 Duration(eta).c_str(), tty_ ? "  " : "\n");
    std::fflush(stderr);
  }
  void Finish() {
    if (on_ && tty_) std::fprintf(stderr, "\n");
  }

 private:
  bool on_, tty_;
  int next_pct_ = 0;
};

void WriteReturnsPlot(const fs::path& path, const std::vector<rl::EpisodeRecord>& eps, const std::string& title) {
  std::vector<double> x, y, mx, my;
  double window = 0.0;
  for (std::size_t i = 0; i < eps.size(); ++i) {
    x.push_back(static_cast<double>(eps[i].global_step));
    y.push_back(eps[i].ret);
    window += eps[i].ret;
    if (i >= 10) window -= eps[i - 10].ret;
    if (i + 1 >= 10) {
      mx.push_back(x.back());
      my.push_back(window / 10.0);
    }
  }
  Plot p(title, "environment steps", "episodic return");
  p.Scatter("episodes", x, y, {170, 190, 230}, 2);
  p.Line("moving average of 10", mx, my, {20, 60, 160});
  SavePlots(path, {p}, 1, 900, 520);
}

struct EvalSpec {
  std::vector<std::string> tracks;
  int trials = 20;
  std::uint64_t seed = 1000;
  bool stochastic = false;
};

json Evaluate(const rl::PolicyModel& policy, const std::string& where, const EvalSpec& e, bool progress) {
  json out = json::object();
  for (const std::string& dir : e.tracks) {
    const TrackModel track = TrackModel::Load(dir);
    rl::TrialOptions o;
    o.trials = e.trials;
    o.seed = e.seed;
    o.deterministic = !e.stochastic;
    const auto t0 = std::chrono::steady_clock::now();
    const std::vector<rl::TrialResult> trials = rl::RunPolicyTrials(track, policy, o, where);
    const rl::TrialSummary s = rl::Summarize(trials);
    json j = s.ToJson();
    j["track"] = track.name();
    j["seed"] = e.seed;
    j["deterministic"] = !e.stochastic;
    j["wall_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    json per = json::array();
    for (const rl::TrialResult& t : trials) {
      per.push_back({{"trial", t.trial},
                     {"success", t.success},
                     {"collision", t.collision},
                     {"collision_kind", t.diverged ? "diverged" : CollisionKindName(t.collision_kind)},
                     {"timed_out", t.timed_out},
                     {"laps_completed", t.laps_completed},
                     {"lap_times_s", t.lap_times},
                     {"race_time_s", t.success ? json(t.race_time) : json(nullptr)},
                     {"sim_time_s", t.sim_time},
                     {"progress_m", t.progress},
                     {"max_speed_mps", t.max_speed},
                     {"start", {t.start.x, t.start.y, t.start.yaw}}});
    }
    j["per_trial"] = per;
    if (progress) {
      std::fprintf(stderr, "ppo eval %s: %d/%d successes", track.name().c_str(), s.successes, s.trials);
      if (s.successes > 0) std::fprintf(stderr, ", 2-lap time %.2f ± %.2f s", s.time_mean, s.time_sd);
      std::fprintf(stderr, "\n");
    }
    out[track.name()] = j;
  }
  return out;
}

void AddEvalOptions(CLI::App* app, EvalSpec* e, const char* tracks_help) {
  app->add_option("--eval-track", e->tracks, tracks_help);
  app->add_option("--trials", e->trials, "Trials per evaluation track (Table 1: 20)")->check(CLI::Range(1, 100000))->capture_default_str();
  app->add_option("--eval-seed", e->seed, "Seed of the trials' starts and LiDAR noise (the same for every agent)")
      ->capture_default_str();
  app->add_flag("--stochastic", e->stochastic, "Evaluate with sampled actions instead of the policy's mode");
}

template <class F>
int Guard(const char* what, F&& body) {
  try {
    return body();
  } catch (const Error& e) {
    std::fprintf(stderr, "gtos-trainer %s: error: %s\n", what, OneLine(e.what()).c_str());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gtos-trainer %s: internal error: %s\n", what, OneLine(e.what()).c_str());
    return 70;
  }
}

}  // namespace

int PpoMain(int argc, char** argv) {
  CLI::App app{"gtos-trainer ppo: PPO (CleanRL's ppo.py / ppo_continuous_action.py) on the F1TENTH racing env of a\n"
               "track (--track, --mode) or on CartPole-v1 (--env cartpole, the CleanRL oracle). Writes\n"
               "OUT/policy.gtospol, OUT/summary.json, OUT/returns.png, OUT/episodes.csv, OUT/iterations.csv.\n"
               "Defaults are the paper's for racing (1M steps, 7 envs x 1000 steps, ...) and ppo.py's for CartPole.",
               "gtos-trainer ppo"};
  std::string env_name = "racing", track_dir, mode_name = "continuous", out;
  std::optional<std::int64_t> steps;
  std::optional<std::uint64_t> seed;
  std::optional<int> threads, envs, env_steps, minibatches, epochs;
  std::optional<double> lr, ent_coef;
  std::optional<std::vector<int>> hidden;
  bool quiet = false, bootstrap = false;
  std::optional<double> speed_min, speed_max, time_limit;
  EvalSpec eval;
  app.add_option("--env", env_name, "racing (the F1TENTH env of --track) or cartpole")
      ->check(CLI::IsMember({"racing", "cartpole"}))
      ->capture_default_str();
  app.add_option("--track", track_dir, "Track folder to train on (racing)");
  app.add_option("--mode", mode_name, "Racing actions: continuous ([steer, speed] from a Gaussian) or discrete "
                 "(steer 0.3, -0.3, 0 rad at 5 m/s)")
      ->check(CLI::IsMember({"continuous", "discrete"}))
      ->capture_default_str();
  app.add_option("--out", out, "Output directory")->required();
  app.add_option("--steps", steps, "Environment steps in total (rounded down to whole batches, as CleanRL)");
  app.add_option("--seed", seed, "Seed (init, actions, resets, shuffling)");
  app.add_option("--threads", threads, "Threads stepping the envs and computing the minibatch parts (results do not depend on it)");
  app.add_option("--envs", envs, "Environments stepped in parallel");
  app.add_option("--env-steps", env_steps, "Steps per env between updates");
  app.add_option("--minibatches", minibatches, "Minibatches per epoch");
  app.add_option("--epochs", epochs, "Update epochs per batch");
  app.add_option("--lr", lr, "Initial learning rate (annealed linearly to 0)")->check(cli::Finite());
  app.add_option("--ent-coef", ent_coef, "Entropy coefficient")->check(cli::Finite());
  app.add_option("--hidden", hidden, "Hidden layer widths of both networks (default 64 64)");
  app.add_option("--speed-min", speed_min, "Racing, continuous: lowest speed command (m/s; default 0, a variant)")->check(cli::Finite());
  app.add_option("--speed-max", speed_max, "Racing, continuous: highest speed command (m/s; default the vehicle's 20)")->check(cli::Finite());
  app.add_option("--time-limit", time_limit, "Racing: episode and success time limit (s; default laps * length / 2 m/s + 10 s)")->check(cli::Finite());
  app.add_flag("--bootstrap-truncation", bootstrap, "Bootstrap episodes cut by the time limit with V(final observation) "
               "(CleanRL does not)");
  AddEvalOptions(&app, &eval, "After training, run the Table 1 trials of the policy on this track (repeatable; racing only)");
  app.add_flag("--quiet", quiet, "No progress bar");
  if (const auto rc = cli::Parse(app, argc, argv, "gtos-trainer ppo")) return *rc;
  return Guard("ppo", [&]() -> int {
    const bool cartpole = env_name == "cartpole";
    if (!cartpole && track_dir.empty()) throw Error("--track is required for the racing env (or give --env cartpole)");
    if (cartpole && !track_dir.empty()) throw Error("--track is for the racing env; --env cartpole takes none");
    if (cartpole && !eval.tracks.empty()) throw Error("--eval-track evaluates racing policies; --env cartpole has none");
    const rl::RacingMode mode = rl::ParseRacingMode(mode_name, "--mode");
    rl::PpoConfig cfg = cartpole ? rl::PpoConfig::CleanRlDiscrete() : rl::PpoConfig::PaperRacing(mode == rl::RacingMode::kContinuous);
    if (steps) cfg.total_steps = *steps;
    if (seed) cfg.seed = *seed;
    if (threads) cfg.threads = *threads;
    if (envs) cfg.num_envs = *envs;
    if (env_steps) cfg.num_steps = *env_steps;
    if (minibatches) cfg.num_minibatches = *minibatches;
    if (epochs) cfg.update_epochs = *epochs;
    if (lr) cfg.lr = *lr;
    if (ent_coef) cfg.ent_coef = *ent_coef;
    if (hidden) cfg.hidden = *hidden;
    cfg.bootstrap_truncation = bootstrap;
    cfg.Validate();

    std::unique_ptr<TrackModel> track;
    rl::RacingEnvConfig env_cfg;
    env_cfg.mode = mode;
    if (speed_min) env_cfg.speed_min = *speed_min;
    if (speed_max) env_cfg.speed_max = *speed_max;
    if (time_limit) env_cfg.time_limit = *time_limit;
    try {
      env_cfg.Validate();
    } catch (const Error& e) {
      throw Error(std::string(e.what()) + " (--speed-min, --speed-max, --time-limit)");
    }
    rl::EnvFactory factory;
    if (cartpole) {
      factory = [](int) { return std::make_unique<rl::CartPole>(); };
    } else {
      track = std::make_unique<TrackModel>(TrackModel::Load(track_dir));
      factory = [&](int) { return std::make_unique<rl::RacingEnv>(*track, env_cfg); };
    }
    const fs::path out_dir(out);
    fs::create_directories(out_dir);
    const std::string label = cartpole ? "CartPole-v1, discrete" : track->name() + ", " + rl::RacingModeName(mode);

    rl::PpoTrainer trainer(cfg, factory);
    Progress bar(!quiet);
    const auto t0 = std::chrono::steady_clock::now();
    double rollout_s = 0.0, update_s = 0.0;
    std::ostringstream iters;
    iters << "iteration,global_step,lr,pg_loss,v_loss,entropy,approx_kl,clipfrac,grad_norm,explained_variance,rollout_s,"
             "update_s,episodes,return_last20\n";
    rl::TrainPpo(&trainer, [&](const rl::PpoTrainer& t, const rl::IterationStats& s) {
      rollout_s += s.rollout_s;
      update_s += s.update_s;
      const double r20 = MeanOfLast(t.episodes(), 20);
      iters << s.iteration << ',' << s.global_step << ',' << s.lr << ',' << s.pg_loss << ',' << s.v_loss << ',' << s.entropy << ','
            << s.approx_kl << ',' << s.clipfrac << ',' << s.grad_norm << ',' << s.explained_variance << ',' << s.rollout_s << ','
            << s.update_s << ',' << t.episodes().size() << ',' << r20 << '\n';
      bar.Update(s.global_step, static_cast<std::int64_t>(cfg.num_iterations()) * cfg.batch_size(),
                 std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), r20);
    });
    bar.Finish();
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

    const rl::PolicyModel policy = trainer.Snapshot();
    const fs::path policy_path = out_dir / "policy.gtospol";
    const std::string sha = rl::SavePolicy(policy_path, policy);
    const auto& eps = trainer.episodes();
    std::ostringstream ecsv;
    ecsv << "global_step,return,length,env\n";
    for (const rl::EpisodeRecord& e : eps) ecsv << e.global_step << ',' << e.ret << ',' << e.length << ',' << e.env << '\n';
    io::WriteFileAtomic(out_dir / "episodes.csv", ecsv.str());
    io::WriteFileAtomic(out_dir / "iterations.csv", iters.str());
    WriteReturnsPlot(out_dir / "returns.png", eps, "PPO on " + label + ": episodic return");

    json summary;
    summary["env"] = cartpole ? "cartpole" : "f1tenth_racing";
    summary["track"] = cartpole ? json(nullptr) : json(track->name());
    summary["mode"] = cartpole ? "discrete" : rl::RacingModeName(mode);
    summary["env_config"] = policy.env;
    summary["config"] = cfg.ToJson();
    summary["threads"] = cfg.threads;
    summary["steps"] = trainer.global_step();
    summary["iterations"] = trainer.iteration();
    summary["wall_s"] = wall;
    summary["steps_per_s"] = static_cast<double>(trainer.global_step()) / wall;
    summary["rollout_s"] = rollout_s;
    summary["update_s"] = update_s;
    summary["episodes"] = eps.size();
    summary["return_mean_last20"] = MeanOfLast(eps, 20);
    summary["return_mean_last100"] = MeanOfLast(eps, 100);
    summary["policy"] = policy_path.string();
    summary["policy_sha256"] = sha;
    if (!eval.tracks.empty()) summary["evaluation"] = Evaluate(policy, policy_path.string(), eval, !quiet);
    io::WriteJsonAtomic(out_dir / "summary.json", summary);
    std::fprintf(stderr, "gtos-trainer ppo: %lld steps in %s (%.0f steps/s; rollouts %.1f s, updates %.1f s), %zu episodes, "
                 "mean return of the last 20 %.2f; policy %s\n",
                 static_cast<long long>(trainer.global_step()), Duration(wall).c_str(), summary["steps_per_s"].get<double>(),
                 rollout_s, update_s, eps.size(), MeanOfLast(eps, 20), policy_path.string().c_str());
    return 0;
  });
}

int PpoEvalMain(int argc, char** argv) {
  CLI::App app{"gtos-trainer ppo-eval: the Table 1 trials of a PPO policy (slightly different starts along the race line;\n"
               "success = the policy's laps without collision within its time limit). Prints JSON.",
               "gtos-trainer ppo-eval"};
  std::string policy_file;
  EvalSpec eval;
  app.add_option("--policy", policy_file, "Policy file (gtos-trainer ppo's policy.gtospol)")->required();
  AddEvalOptions(&app, &eval, "Track folder to run the trials on (repeatable)");
  if (const auto rc = cli::Parse(app, argc, argv, "gtos-trainer ppo-eval")) return *rc;
  return Guard("ppo-eval", [&]() -> int {
    if (eval.tracks.empty()) throw Error("--eval-track: give at least one track folder");
    const rl::PolicyModel policy = rl::LoadPolicy(policy_file);
    const json j = Evaluate(policy, policy_file, eval, true);
    std::cout << j.dump(2) << "\n";
    return 0;
  });
}

}  // namespace gtos::trainer
