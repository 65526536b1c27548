#include "coordinator/enumerate.h"

#include <atomic>
#include <chrono>
#include <cstdio>
#include <memory>
#include <mutex>
#include <thread>

#include <nlohmann/json.hpp>

#include "common/core/csv.h"
#include "common/core/error.h"
#include "common/core/random.h"
#include "common/game/dataset.h"
#include "common/io/atomic_file.h"
#include "common/planner/race_setup.h"
#include "coordinator/race_segment.h"

namespace gtos::coord {
namespace fs = std::filesystem;
namespace {

constexpr std::uint64_t kStageId = 6;

struct Population {
  opt::Archive archive;
  std::vector<int> dpp1, dpp2;
};

Population ReadPopulation(const fs::path& csv) {
  std::error_code ec;
  if (!fs::is_regular_file(csv, ec)) {
    throw Error(csv.string() + ": not found (run the synthesize stage first: --stages synthesize,enumerate)");
  }
  CsvOptions o;
  o.header_row = true;
  o.expected_columns = 19;
  const NumericTable t = ReadNumericCsv(csv, o);
  Population p;
  for (std::size_t r = 0; r < t.rows(); ++r) {
    opt::GenomeRecord g;
    g.generation = static_cast<int>(t.at(r, 1));
    g.index = static_cast<int>(t.at(r, 2));
    for (int k = 0; k < AgentParams::kDim; ++k) g.theta.push_back(t.at(r, 3 + static_cast<std::size_t>(k)));
    g.v = {t.at(r, 11), t.at(r, 12)};
    g.crash_rate = t.at(r, 13);
    g.overtake_rate = t.at(r, 14);
    const int id = static_cast<int>(p.archive.Add(g));
    if (t.at(r, 17) != 0.0) p.dpp1.push_back(id);
    if (t.at(r, 18) != 0.0) p.dpp2.push_back(id);
  }
  if (p.dpp1.empty() || p.dpp2.empty()) {
    throw Error(csv.string() + ": no P_DPP1 / P_DPP2 flags set (the synthesize stage could not draw the DPP "
                "subsets: lower synthesize.dpp_size or run more generations)");
  }
  return p;
}

// Everything a worker thread needs to play subtree tasks (its own Race: not shared).
struct Worker {
  std::unique_ptr<Race> race;
  std::unique_ptr<RaceSegmentSimulator> sim;
};

}  // namespace

EnumerationSummary RunEnumeration(const CoordinatorConfig& config, const EnumerationOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  const EnumerateSection& e = config.enumerate;
  const Population pop = ReadPopulation(options.run_dir / "population.csv");
  game::ObjectiveGameConfig g;
  g.num_segments = e.segments;
  g.num_objectives = 2;
  g.step = e.step;
  g.horizon_s = e.horizon_s;
  g.Validate();
  game::SolveOptions solve;
  solve.cfr = e.cfr_plus == 1 ? game::CfrOptions::Plus() : game::CfrOptions::Vanilla();
  solve.max_iterations = e.max_iterations;
  solve.target_nash_conv = e.target_nash_conv;
  solve.Validate();

  const TrackModel track = TrackModel::Load(ResolveTrack(config.run.track, options.deploy_dir));
  const VehicleParams vehicle;
  const RaceLine line = PlannerLine(track, vehicle);
  const SpiralLut& lut = SharedSpiralLut(options.lut_path);
  RolloutConfig rollout;
  rollout.lidar_hz = e.lidar_hz;

  // Pairs and their starts (a pure function of the run seed and the pair index).
  struct Pair {
    int ego, opp;
    CarStart start[2];
    std::uint64_t seed;
  };
  std::vector<Pair> pairs;
  for (int a : pop.dpp1) {
    for (int b : pop.dpp2) {
      const int idx = static_cast<int>(pairs.size());
      Rng rng(DeriveSeed(DeriveSeed(config.run.seed, kStageId), static_cast<std::uint64_t>(idx)));
      const double s = rng.Uniform(0.0, line.line.length());
      const bool ego_ahead = rng.Uniform() < 0.5;
      const double s_ego = ego_ahead ? s + e.gap_m : s, s_opp = ego_ahead ? s : s + e.gap_m;
      Pair p{a, b, {Race::OnLine(line, s_ego, 0.0, std::min(e.start_speed_mps, line.SpeedAt(s_ego))),
                    Race::OnLine(line, s_opp, 0.0, std::min(e.start_speed_mps, line.SpeedAt(s_opp)))},
             rng.NextU64()};
      pairs.push_back(p);
      if (e.max_pairs > 0 && static_cast<int>(pairs.size()) >= e.max_pairs) break;
    }
    if (e.max_pairs > 0 && static_cast<int>(pairs.size()) >= e.max_pairs) break;
  }
  const int J = g.num_joint_actions();
  const int n_tasks = static_cast<int>(pairs.size()) * J;
  std::vector<game::SubtreeResult> results(static_cast<std::size_t>(n_tasks));
  std::atomic<int> next{0}, done{0};
  std::mutex error_mutex;
  std::string error;
  auto work = [&] {
    Worker w;
    w.race = std::make_unique<Race>(track, line, lut, vehicle);
    w.sim = std::make_unique<RaceSegmentSimulator>(w.race.get(), &pop.archive, rollout);
    while (true) {
      const int t = next.fetch_add(1);
      if (t >= n_tasks) return;
      try {
        const Pair& p = pairs[static_cast<std::size_t>(t / J)];
        const RaceSnapshot start = w.race->Start(p.start, p.seed);
        game::ObjectivePoint ve, vo;
        ve.v = {pop.archive[p.ego].v[0], pop.archive[p.ego].v[1], 0, 0};
        vo.v = {pop.archive[p.opp].v[0], pop.archive[p.opp].v[1], 0, 0};
        results[static_cast<std::size_t>(t)] = game::EnumerateSubtree(*w.sim, start, ve, vo, g, t % J);
      } catch (const std::exception& ex) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (error.empty()) error = ex.what();
        next = n_tasks;
        return;
      }
      const int d = ++done;
      if (options.progress && (d == n_tasks || d % std::max(1, n_tasks / 40) == 0)) {
        const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        const double rate = d / std::max(el, 1e-9);
        std::fprintf(stderr, "enumerate: %d/%d subtree tasks (%d trees)  %.2f tasks/s  ETA %.0f s\n", d, n_tasks,
                     static_cast<int>(pairs.size()), rate, (n_tasks - d) / std::max(rate, 1e-9));
      }
    }
  };
  std::vector<std::thread> threads;
  for (int i = 0; i < std::max(1, options.workers); ++i) threads.emplace_back(work);
  for (auto& th : threads) th.join();
  if (!error.empty()) throw Error("enumerate: " + error);

  // Merge, solve and collect, in pair order.
  EnumerationSummary sum;
  game::RegretDataset dataset(g);
  nlohmann::json trees = nlohmann::json::array();
  for (std::size_t p = 0; p < pairs.size(); ++p) {
    const std::span<const game::SubtreeResult> parts(results.data() + p * J, static_cast<std::size_t>(J));
    const game::ObjectivePoint ve{{pop.archive[pairs[p].ego].v[0], pop.archive[pairs[p].ego].v[1], 0, 0}};
    const game::ObjectivePoint vo{{pop.archive[pairs[p].opp].v[0], pop.archive[pairs[p].opp].v[1], 0, 0}};
    const game::EnumeratedTree tree = game::MergeSubtrees(g, ve, vo, parts);
    std::int64_t segs = 0;
    for (const auto& part : parts) segs += part.segments_simulated;
    const game::ObjectiveGame og = game::BuildObjectiveGame(tree);
    const game::TreeSolution sol = game::SolveObjectiveGame(og, solve);
    dataset.AddTree(static_cast<int>(p), og, sol, segs);
    sum.segments_simulated += segs;
    sum.games += g.num_games();
    sum.segments_naive += g.num_games() * g.num_segments;
    const double nc = sol.solve.nash.nash_conv;
    sum.mean_nash_conv += nc;
    sum.max_nash_conv = std::max(sum.max_nash_conv, nc);
    trees.push_back({{"tree", p}, {"ego_id", pairs[p].ego}, {"opp_id", pairs[p].opp}, {"segments_simulated", segs},
                     {"cfr_iterations", sol.solve.iterations}, {"converged", sol.solve.converged}, {"nash_conv_m", nc}});
  }
  sum.trees = static_cast<int>(pairs.size());
  if (sum.trees > 0) sum.mean_nash_conv /= sum.trees;
  const fs::path ds_dir = options.run_dir / "dataset";
  fs::create_directories(ds_dir);
  dataset.Write(ds_dir, ConfigHash(config));
  sum.dataset_rows = dataset.rows();
  sum.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  nlohmann::json report = {{"trees", sum.trees},
                           {"games", sum.games},
                           {"segments_simulated", sum.segments_simulated},
                           {"segments_full_replay", sum.segments_naive},
                           {"segments_per_tree_prefix_shared", g.num_segment_nodes()},
                           {"mean_nash_conv_m", sum.mean_nash_conv},
                           {"max_nash_conv_m", sum.max_nash_conv},
                           {"mean_exploitability_m", 0.5 * sum.mean_nash_conv},  // NashConv / 2
                           {"max_exploitability_m", 0.5 * sum.max_nash_conv},
                           {"dataset_rows", sum.dataset_rows},
                           {"wall_s", sum.seconds},
                           {"games_per_s", sum.seconds > 0 ? static_cast<double>(sum.games) / sum.seconds : 0.0},
                           {"per_tree", trees}};
  fs::create_directories(options.run_dir / "enumerate");
  io::WriteJsonAtomic(options.run_dir / "enumerate" / "report.json", report);
  return sum;
}

}  // namespace gtos::coord
