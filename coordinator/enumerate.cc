#include "coordinator/enumerate.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <span>

#include <nlohmann/json.hpp>

#include "common/core/error.h"
#include "common/game/dataset.h"
#include "common/io/atomic_file.h"
#include "common/jobs/runtime.h"
#include "common/tasks/enumerate_task.h"
#include "coordinator/synthesize.h"

namespace gtos::coord {
namespace fs = std::filesystem;

EnumerationSummary RunEnumeration(const StageContext& options) {
  const config::RunConfig& config = *options.config;
  const auto t0 = std::chrono::steady_clock::now();
  const stages::EnumerateSection& e = config.Get<stages::EnumerateSection>();
  game::SolveOptions solve;
  solve.cfr = e.cfr_plus == 1 ? game::CfrOptions::Plus() : game::CfrOptions::Vanilla();
  solve.max_iterations = e.max_iterations;
  solve.target_nash_conv = e.target_nash_conv;
  solve.Validate();

  const fs::path track_dir = config::ResolveTrack(config.run.track, options.deploy_dir);
  const fs::path population_csv = options.run_dir / "population.csv";
  const tasks::EnumerationModel model(config, population_csv, tasks::SpaceFileOf(population_csv), track_dir,
                                      options.lut_path);
  const game::ObjectiveGameConfig& g = model.g;
  const auto& pairs = model.pairs;
  const int J = g.num_joint_actions();
  const int n_tasks = model.num_tasks();

  const jobs::JobSpec job = tasks::EnumerateJob(config, options.run_id, track_dir, population_csv);
  const std::vector<std::string> raw = jobs::RunIndexedTasks(
      options.jobs, options.workers, options.lut_path, job, n_tasks,
      nlohmann::json{{"trees", pairs.size()},
                     {"games", static_cast<std::int64_t>(pairs.size()) * g.num_games()},
                     {"segments_per_tree", g.num_segment_nodes()},
                     {"subtree_tasks_per_tree", J}}
          .dump(),
      "enumerate", "subtree tasks (" + std::to_string(pairs.size()) + " trees)", options.progress);
  std::vector<game::SubtreeResult> results;
  results.reserve(raw.size());
  for (int t = 0; t < n_tasks; ++t) {
    results.push_back(tasks::DecodeSubtreeResult(raw[static_cast<std::size_t>(t)]));
    if (results.back().first_joint != t % J) throw Error("enumerate: task " + std::to_string(t) + " returned another subtree");
  }

  // Merge, solve and collect, in pair order.
  EnumerationSummary sum;
  game::RegretDataset dataset(g, tasks::FeatureKindOf(config.Get<stages::EnumerateSection>()));
  nlohmann::json trees = nlohmann::json::array();
  for (std::size_t p = 0; p < pairs.size(); ++p) {
    const std::span<const game::SubtreeResult> parts(results.data() + p * J, static_cast<std::size_t>(J));
    const game::ObjectivePoint ve = model.V(pairs[p].ego), vo = model.V(pairs[p].opp);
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
                     {"ego_start_s_m", pairs[p].start_s[0]}, {"opp_start_s_m", pairs[p].start_s[1]},
                     {"cfr_iterations", sol.solve.iterations}, {"converged", sol.solve.converged}, {"nash_conv_m", nc}});
  }
  sum.trees = static_cast<int>(pairs.size());
  if (sum.trees > 0) sum.mean_nash_conv /= sum.trees;
  const fs::path ds_dir = options.run_dir / "dataset";
  fs::create_directories(ds_dir);
  dataset.Write(ds_dir, config::ConfigHash(config));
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

void PrintEnumerationSummary(const EnumerationSummary& s, const StageContext& c, double) {
  std::fprintf(stderr,
               "enumerate: %d trees, %lld games, %lld segments simulated (full replay: %lld), NashConv mean "
               "%.2e max %.2e m, %lld dataset rows, %.1f s (%.1f games/s); outputs in %s/dataset\n",
               s.trees, static_cast<long long>(s.games), static_cast<long long>(s.segments_simulated),
               static_cast<long long>(s.segments_naive), s.mean_nash_conv, s.max_nash_conv,
               static_cast<long long>(s.dataset_rows), s.seconds,
               s.seconds > 0 ? static_cast<double>(s.games) / s.seconds : 0.0, c.run_dir.c_str());
}

GTOS_STAGE_RUN(enumerate) {
  return StageRunOf<EnumerationSummary>(
      [](const StageContext& c) {
        VerifyPopulation(c);
        return RunEnumeration(c);
      },
      PrintEnumerationSummary);
}

}  // namespace gtos::coord
