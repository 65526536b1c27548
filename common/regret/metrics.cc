#include "common/regret/metrics.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <tuple>

#include "common/core/error.h"

namespace gtos::regret {
namespace {

// Exact ties of the double targets are common; this only absorbs rounding noise.
constexpr double kTieTolerance = 1e-9;

double BestTarget(const RegretData& d, const InfosetRows& g) {
  double best = d.y64[static_cast<std::size_t>(g.rows.front())];
  for (int r : g.rows) best = std::max(best, d.y64[static_cast<std::size_t>(r)]);
  return best;
}

ArgmaxStats Finish(ArgmaxStats s, double agree_sum, double given_up_sum, double differs_given_up_sum) {
  if (s.infosets > 0) {
    s.agreement = agree_sum / s.infosets;
    s.given_up_mean = given_up_sum / s.infosets;
  }
  if (s.differs > 0) s.given_up_when_differs = differs_given_up_sum / s.differs;
  return s;
}

}  // namespace

std::vector<InfosetRows> GroupByInfoset(const RegretData& data, std::span<const int> rows) {
  std::map<std::tuple<int, int, int>, std::size_t> index;
  std::vector<InfosetRows> groups;
  for (int r : rows) {
    const auto key = std::make_tuple(data.tree(r), data.player(r), data.infoset(r));
    auto [it, fresh] = index.emplace(key, groups.size());
    if (fresh) groups.push_back(InfosetRows{data.tree(r), data.player(r), data.infoset(r), {}});
    groups[it->second].rows.push_back(r);
  }
  for (InfosetRows& g : groups) {
    std::sort(g.rows.begin(), g.rows.end(), [&](int a, int b) { return data.action(a) < data.action(b); });
  }
  return groups;
}

ArgmaxStats EvaluateArgmax(const RegretData& data, std::span<const InfosetRows> groups, std::span<const double> score) {
  GTOS_CHECK(static_cast<int>(score.size()) == data.rows, "one score per dataset row");
  ArgmaxStats s;
  double agree = 0, given_up = 0, differs_given_up = 0;
  for (const InfosetRows& g : groups) {
    int chosen = g.rows.front();
    for (int r : g.rows) {
      if (score[static_cast<std::size_t>(r)] > score[static_cast<std::size_t>(chosen)]) chosen = r;
    }
    const double gap = BestTarget(data, g) - data.y64[static_cast<std::size_t>(chosen)];
    ++s.infosets;
    given_up += gap;
    if (gap <= kTieTolerance) {
      agree += 1;
    } else {
      ++s.differs;
      differs_given_up += gap;
    }
  }
  return Finish(s, agree, given_up, differs_given_up);
}

ArgmaxStats UniformRandomArgmax(const RegretData& data, std::span<const InfosetRows> groups) {
  ArgmaxStats s;
  double agree = 0, given_up = 0, differs_given_up = 0, differs = 0;
  for (const InfosetRows& g : groups) {
    const double best = BestTarget(data, g);
    const double n = static_cast<double>(g.rows.size());
    int ties = 0;
    double gap_sum = 0;
    for (int r : g.rows) {
      const double gap = best - data.y64[static_cast<std::size_t>(r)];
      if (gap <= kTieTolerance) {
        ++ties;
      } else {
        gap_sum += gap;
      }
    }
    ++s.infosets;
    agree += ties / n;
    given_up += gap_sum / n;
    differs += (n - ties) / n;
    differs_given_up += gap_sum / n;
  }
  s = Finish(s, agree, given_up, 0.0);
  s.differs = static_cast<int>(std::lround(differs));
  if (differs > 0) s.given_up_when_differs = differs_given_up / differs;
  return s;
}

std::vector<double> MeanTargetPerAction(const RegretData& data, std::span<const int> rows) {
  std::vector<double> sum, count;
  for (int r : rows) {
    const auto a = static_cast<std::size_t>(data.action(r));
    if (a >= sum.size()) {
      sum.resize(a + 1, 0.0);
      count.resize(a + 1, 0.0);
    }
    sum[a] += data.y64[static_cast<std::size_t>(r)];
    count[a] += 1;
  }
  for (std::size_t a = 0; a < sum.size(); ++a) sum[a] = count[a] > 0 ? sum[a] / count[a] : 0.0;
  return sum;
}

}  // namespace gtos::regret
