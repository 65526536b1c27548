#include "common/planner/lattice_planner.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "common/core/angles.h"
#include "common/core/error.h"
#include "common/sim/collision.h"

namespace gtos {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Point at arc length sigma along an open polyline given by samples (x, y, s), s non-decreasing;
// beyond the ends it extends along the first/last segment. The segment: n - 2 when sigma >= s[n - 1],
// else the first i with s[i + 1] >= sigma, found by walking on from *segment (the caller's start:
// 0, or the answer for a smaller sigma), where it is left for the next, larger sigma.
inline void OpenPathPoint(const double* x, const double* y, const double* s, int n, double sigma, int* segment,
                          double* ox, double* oy) {
  int i = n - 2;
  if (!(sigma >= s[n - 1])) {
    int w = *segment;
    while (w < n - 2 && s[w + 1] < sigma) ++w;
    *segment = i = w;
  }
  const double len = s[i + 1] - s[i];
  const double t = len > 1e-12 ? (sigma - s[i]) / len : 0.0;
  *ox = x[i] + t * (x[i + 1] - x[i]);
  *oy = y[i] + t * (y[i + 1] - y[i]);
}

// Arc length of the projection of (px, py) onto an open polyline (n <= PlannerConfig::kSamples):
// the first segment at the smallest distance. Every segment's projection first (a loop without
// dependences, which vectorizes), then the first minimum: the same numbers as one loop that keeps
// the running best.
double OpenPathProject(const double* x, const double* y, const double* s, int n, double px, double py) {
  constexpr int M = PlannerConfig::kSamples;
  double tt[M], dd[M];
  for (int i = 0; i + 1 < n; ++i) {
    const double ex = x[i + 1] - x[i], ey = y[i + 1] - y[i];
    const double len2 = ex * ex + ey * ey;
    double t = len2 > 1e-18 ? ((px - x[i]) * ex + (py - y[i]) * ey) / len2 : 0.0;
    t = t < 0.0 ? 0.0 : (1.0 < t ? 1.0 : t);  // std::clamp(t, 0.0, 1.0)
    const double qx = x[i] + t * ex - px, qy = y[i] + t * ey - py;
    tt[i] = t;
    dd[i] = qx * qx + qy * qy;
  }
  double best = kInf;
  int bi = -1;
  for (int i = 0; i + 1 < n; ++i) {
    if (dd[i] < best) {
      best = dd[i];
      bi = i;
    }
  }
  return bi < 0 ? 0.0 : s[bi] + tt[bi] * (s[bi + 1] - s[bi]);
}

// Stable in-place sort of a few indices (no allocation, unlike std::stable_sort).
template <class Less>
void InsertionSort(int* a, int n, Less less) {
  for (int i = 1; i < n; ++i) {
    const int v = a[i];
    int j = i;
    for (; j > 0 && less(v, a[j - 1]); --j) a[j] = a[j - 1];
    a[j] = v;
  }
}

}  // namespace

void PlannerConfig::Validate() const {
  if (!(base_min > 0.0 && base_max >= base_min && base_speed > 0.0)) {
    throw Error("planner: need 0 < base_min <= base_max and base_speed > 0");
  }
  for (double r : row_offsets) {
    if (!(r > 0.0)) throw Error("planner: 'row_offsets' must be > 0");
  }
  if (!(lateral_accel_fraction > 0.0 && lateral_accel_fraction <= 2.0)) {
    throw Error("planner: 'lateral_accel_fraction' must be in (0, 2]");
  }
  if (verify_candidates < 0 || verify_steps < 1) {
    throw Error("planner: need verify_candidates >= 0 and verify_steps >= 1");
  }
  if (!(map_margin >= 0.0)) throw Error("planner: 'map_margin' must be >= 0");
  if (!(margin_cost >= 0.0)) throw Error("planner: 'margin_cost' must be >= 0");
  if (!(lateral_half_span >= 0.0)) throw Error("planner: 'lateral_half_span' must be >= 0");
  for (double s : speed_scales) {
    if (!(s > 0.0 && s <= 1.5)) throw Error("planner: 'speed_scales' must be in (0, 1.5]");
  }
  if (replan_every < 1) throw Error("planner: 'replan_every' must be >= 1");
  if (!(dt > 0.0)) throw Error("planner: 'dt' must be > 0");
  if (!(track_lookahead_min > 0.0 && track_lookahead_max >= track_lookahead_min)) {
    throw Error("planner: need 0 < track_lookahead_min <= track_lookahead_max");
  }
}

LatticePlanner::LatticePlanner(const TrackModel& track, const RaceLine& line, const SpiralLut& lut,
                               const VehicleParams& vehicle, const PlannerConfig& config)
    : track_(&track), line_(&line), lut_(&lut), vehicle_(vehicle), config_(config) {
  config_.Validate();
  vehicle_.Validate();
}

void LatticePlanner::CandidatePath(const PlannerScratch& s, int spatial, const double** x, const double** y) {
  *x = s.x[spatial].data();
  *y = s.y[spatial].data();
}

PlanStatus LatticePlanner::Plan(const AgentParams& agent, const VehicleState& ego,
                                const OpponentObservation& opp, PlannerMemory* mem,
                                PlannerScratch* sc, PlanStats* stats) const {
  constexpr int R = PlannerConfig::kRows, C = PlannerConfig::kCols, K = PlannerConfig::kSpeeds;
  constexpr int N = PlannerConfig::kSamples;
  PlanStats st;
  const ClosedPolyline& path = line_->line;
  const double ex = ego[kX], ey = ego[kY], epsi = ego[kPsi];
  const double cp = std::cos(epsi), sp = std::sin(epsi);
  const FrenetPoint f = mem->line_segment < 0 ? path.Project(ex, ey) : path.ProjectNear(ex, ey, mem->line_segment);
  mem->line_segment = f.segment;
  const double v = std::max(0.0, ego[kV]);
  const double base = std::clamp(config_.base_min + v * (config_.base_max - config_.base_min) / config_.base_speed,
                                 config_.base_min, config_.base_max);
  const SpiralLutGrid& g = lut_->grid();
  const double kappa0 = std::clamp(std::tan(ego[kDelta]) / vehicle_.wheelbase(), g.k0, g.k1);
  const OccupancyMap& map = track_->map();

  // Previous choice, for hysteresis.
  double prev_sigma0 = 0.0;
  if (mem->has_plan) prev_sigma0 = OpenPathProject(mem->px.data(), mem->py.data(), mem->ps.data(), N, ex, ey);

  // Every goal (in the car's frame) and its spiral, all solved in one batch.
  constexpr int S = PlannerConfig::kSpatial;
  std::array<Pose2, S> goals;
  std::array<SpiralSolveResult, S> solved;
  for (int r = 0; r < R; ++r) {
    const double s_goal = f.s + base + config_.row_offsets[r];
    double gx0, gy0;
    path.PointAt(s_goal, &gx0, &gy0);
    const double h = path.HeadingAt(s_goal);
    const double nx = -std::sin(h), ny = std::cos(h);
    const double v_goal = line_->SpeedAt(s_goal);
    for (int c = 0; c < C; ++c) {
      const int k = r * C + c;
      const double off = C > 1 ? -config_.lateral_half_span + 2.0 * config_.lateral_half_span * c / (C - 1) : 0.0;
      const double gx = gx0 + off * nx, gy = gy0 + off * ny;
      goals[k] = Pose2{cp * (gx - ex) + sp * (gy - ey), -sp * (gx - ex) + cp * (gy - ey), WrapToPi(h - epsi)};
      sc->v_goal[k] = v_goal;
    }
  }
  lut_->SolveAll(goals, kappa0, solved);
  // The valid spirals sampled in one batch (car frame, row u of the batch: spiral row_of[k]).
  std::array<Spiral, S> spirals;
  std::array<int, S> row_of;
  int n_ok = 0;
  for (int k = 0; k < S; ++k) {
    row_of[k] = -1;
    if (solved[k].status != SpiralStatus::kOk) continue;
    row_of[k] = n_ok;
    spirals[n_ok++] = solved[k].spiral;
  }
  double qx[S * N], qy[S * N], qth[S * N], qk[S * N], qs[S * N];
  SampleSpirals(std::span<const Spiral>(spirals.data(), n_ok), N, qx, qy, qth, qk, qs);
  // Per goal: samples in the world frame, curvature, length and the costs that need no map. The
  // footprint tests (the costliest part) come later and only where they can decide the choice.
  for (int r = 0; r < R; ++r) {
    for (int c = 0; c < C; ++c) {
      const int k = r * C + c;
      sc->sampled[k] = false;
      sc->footprint[k] = PlannerScratch::kUntested;
      const SpiralSolveResult& res = solved[k];
      if (res.status != SpiralStatus::kOk) {
        ++st.unreachable;
        continue;
      }
      sc->sampled[k] = true;
      const int u = row_of[k] * N;
      double kmax = 0.0;
      for (int j = 0; j < N; ++j) {
        sc->x[k][j] = ex + cp * qx[u + j] - sp * qy[u + j];
        sc->y[k][j] = ey + sp * qx[u + j] + cp * qy[u + j];
        sc->th[k][j] = epsi + qth[u + j];
        kmax = std::max(kmax, std::fabs(qk[u + j]));
      }
      sc->max_kappa[k] = kmax;
      sc->length[k] = res.spiral.s;
      double hyst = 0.0;
      if (mem->has_plan) {
        // The previous path's points at the samples' arc lengths (increasing: one walk along it),
        // the squared distances, then their sum in sample order.
        double d2[N];
        int seg = 0;
        for (int j = 0; j < N; ++j) {
          double hx, hy;
          OpenPathPoint(mem->px.data(), mem->py.data(), mem->ps.data(), N, prev_sigma0 + qs[u + j], &seg, &hx, &hy);
          const double dx = sc->x[k][j] - hx, dy = sc->y[k][j] - hy;
          d2[j] = dx * dx + dy * dy;
        }
        for (int j = 0; j < N; ++j) hyst += d2[j];
        hyst /= N;
      }
      const double dc = c - (C - 1) / 2.0;
      sc->shape_cost[k] = agent.w_mc() * 2.0 * kmax + agent.w_al() * 0.5 * res.spiral.s +
                          agent.w_hys() * 0.25 * hyst + agent.w_do() * 0.1 * dc * dc;
    }
  }

  // The footprint tests of candidate k: a wall contact makes it infeasible (test_walls); then the
  // footprint grown by the wall margin touching one adds margin_cost to its shape cost
  // (test_margin: the sum's last term, so a shape cost without it is a lower bound of the one
  // with it).
  const auto test_walls = [&](int k) {
    if (PathHitsMap(map, sc->x[k].data(), sc->y[k].data(), sc->th[k].data(), 1, N, vehicle_.length,
                    vehicle_.width)) {
      ++st.map_collisions;
      sc->footprint[k] = PlannerScratch::kHitsWall;
      return;
    }
    sc->footprint[k] = PlannerScratch::kOffWalls;
  };
  const auto test_margin = [&](int k) {
    // The margin applies beyond the first third of the path, so that a car already close to a
    // wall still prefers the paths that lead away from it.
    const bool close = config_.map_margin > 0.0 &&
                       PathHitsMap(map, sc->x[k].data(), sc->y[k].data(), sc->th[k].data(), std::max(1, (N + 2) / 3),
                                   N, vehicle_.length + 2.0 * config_.map_margin,
                                   vehicle_.width + 2.0 * config_.map_margin);
    sc->footprint[k] = close ? PlannerScratch::kNearWall : PlannerScratch::kClear;
    sc->shape_cost[k] = sc->shape_cost[k] + (close ? config_.margin_cost : 0.0);
  };
  const auto untested = [&](int k) { return sc->sampled[k] && sc->footprint[k] == PlannerScratch::kUntested; };
  // Both tests done (or the first failed): the candidate's costs are final.
  const auto unresolved = [&](int k) {
    return sc->sampled[k] &&
           (sc->footprint[k] == PlannerScratch::kUntested || sc->footprint[k] == PlannerScratch::kOffWalls);
  };
  const auto resolve = [&](int k) {
    if (sc->footprint[k] == PlannerScratch::kUntested) test_walls(k);
    if (sc->footprint[k] == PlannerScratch::kOffWalls) test_margin(k);
  };
  if (sc->evaluate_all) {
    for (int k = 0; k < PlannerConfig::kSpatial; ++k) {
      if (unresolved(k)) resolve(k);
    }
  }
  // The least max curvature over the feasible candidates: test in increasing max|kappa| (ties by
  // index) up to the first feasible one.
  double min_kappa = kInf;
  {
    std::array<int, PlannerConfig::kSpatial> order;
    int n = 0;
    for (int k = 0; k < PlannerConfig::kSpatial; ++k) {
      if (sc->sampled[k]) order[n++] = k;
    }
    InsertionSort(order.data(), n, [&](int a, int b) { return sc->max_kappa[a] < sc->max_kappa[b]; });
    for (int i = 0; i < n; ++i) {
      const int k = order[i];
      if (untested(k)) test_walls(k);
      if (sc->feasible(k)) {
        min_kappa = sc->max_kappa[k];
        break;
      }
    }
  }
  // The fastest lattice speed over the feasible candidates: the speeds scale v_goal, which is the
  // same along a row, so a feasible candidate in the row of the highest v_goal that has one.
  {
    std::array<int, R> rows;
    for (int r = 0; r < R; ++r) rows[r] = r;
    InsertionSort(rows.data(), R, [&](int a, int b) { return sc->v_goal[a * C] > sc->v_goal[b * C]; });
    for (int r : rows) {
      // One known feasible candidate of the row settles it; else test from the centre column out
      // (the race line's: the likeliest to be off the walls).
      bool found = false;
      for (int k = r * C; k < (r + 1) * C && !found; ++k) found = sc->feasible(k);
      for (int i = 0; i < C && !found; ++i) {
        const int c = C / 2 + (i % 2 ? (i + 1) / 2 : -(i / 2));
        const int k = r * C + c;
        if (c < 0 || c >= C || !untested(k)) continue;
        test_walls(k);
        found = sc->feasible(k);
      }
      if (found) break;
    }
  }

  // Opponent motion: constant velocity estimated from its position at the previous plan.
  double ovx = 0.0, ovy = 0.0;
  if (opp.present && mem->has_opp) {
    const double tp = config_.replan_every * config_.dt;
    ovx = (opp.x - mem->opp_x) / tp;
    ovy = (opp.y - mem->opp_y) / tp;
  }
  double vmax = 0.0;
  for (int k = 0; k < PlannerConfig::kSpatial; ++k) {
    if (!sc->feasible(k)) continue;
    for (int q = 0; q < K; ++q) vmax = std::max(vmax, agent.gamma() * config_.speed_scales[q] * sc->v_goal[k]);
  }
  // Loop invariants of the opponent term. Sample poses whose box centre is farther from the
  // opponent's predicted centre than both half diagonals (loosened by 1e-9) cannot overlap it:
  // BoxesOverlap's own bounding-circle test would say so; the others go to BoxesOverlap.
  const double opp_speed = std::hypot(ovx, ovy);
  const double opp_dist = std::hypot(opp.x - ex, opp.y - ey);
  const double half_diag = 0.5 * std::sqrt(vehicle_.length * vehicle_.length + vehicle_.width * vehicle_.width);
  const double near2 = 4.0 * half_diag * half_diag * (1.0 + 1e-9);
  // Candidate (k, q)'s cost from its current shape cost: the opponent term (when its path meets
  // the opponent) is kept in opp_cost, so that a cost is recomputed the same way once k's
  // footprint is known.
  const auto candidate_cost = [&](int k, int q) {
    const double vc = agent.gamma() * config_.speed_scales[q] * sc->v_goal[k];
    const double cost = sc->shape_cost[k] + agent.w_v1() * (vmax + 1.0 - vc) +
                        agent.w_v2() * (sc->max_kappa[k] - min_kappa) * vc;
    return sc->opp_conflict[k * K + q] ? cost + sc->opp_cost[k * K + q] : cost;
  };
  for (int k = 0; k < PlannerConfig::kSpatial; ++k) {
    for (int q = 0; q < K; ++q) {
      const int idx = k * K + q;
      sc->opp_conflict[idx] = false;
      if (!sc->sampled[k] || sc->footprint[k] == PlannerScratch::kHitsWall || min_kappa == kInf) {
        sc->cost[idx] = kInf;
        continue;
      }
      const double vc = agent.gamma() * config_.speed_scales[q] * sc->v_goal[k];
      if (opp.present) {
        const double reach = sc->length[k] + opp_speed * sc->length[k] / std::max(vc, 0.1) + 1.0;
        if (opp_dist <= reach) {
          // The sample times t_j = (S j / (N - 1)) / max(vc, 0.1), first by products (relative
          // error ~1e-15: the opponent moves < 1e-13 m) against the bound widened by 1e-9 m^2,
          // over all samples at once; only samples that pass get the exact t_j and BoxesOverlap.
          const double vt = std::max(vc, 0.1);
          const double scale = sc->length[k] / (N - 1) / vt;
          double d2[N];
          for (int j = 1; j < N; ++j) {
            const double ta = scale * j;
            const double dx = sc->x[k][j] - (opp.x + ovx * ta), dy = sc->y[k][j] - (opp.y + ovy * ta);
            d2[j] = dx * dx + dy * dy;
          }
          bool near = false;  // any sample within the bound (a loop that vectorizes)
          for (int j = 1; j < N; ++j) near |= !(d2[j] > near2 + 1e-9);
          bool conflict = false;
          for (int j = 1; j < N && near && !conflict; ++j) {
            if (d2[j] > near2 + 1e-9) continue;
            const double t = (sc->length[k] * j / (N - 1)) / vt;
            const double oxt = opp.x + ovx * t, oyt = opp.y + ovy * t;
            const double dx = sc->x[k][j] - oxt, dy = sc->y[k][j] - oyt;
            if (dx * dx + dy * dy > near2) continue;
            conflict = BoxesOverlap(OrientedBox{sc->x[k][j], sc->y[k][j], sc->th[k][j], vehicle_.length, vehicle_.width},
                                    OrientedBox{oxt, oyt, opp.yaw, vehicle_.length, vehicle_.width});
          }
          if (conflict) {
            const double th_end = sc->th[k][N - 1];
            const double closing = vc - (ovx * std::cos(th_end) + ovy * std::sin(th_end));
            sc->opp_cost[idx] = agent.w_co() * config_.opponent_cost * std::max(config_.min_closing_speed, closing);
            sc->opp_conflict[idx] = true;
            ++st.opponent_conflicts;
          }
        }
      }
      sc->cost[idx] = candidate_cost(k, q);
    }
  }
  // The cheapest candidate (the first of equal ones). A cost whose footprint tests are not both
  // done is a lower bound of its own: when the least is such a bound, they are done (infeasible:
  // +inf; near a wall: the margin added) and the search repeats, so the answer is the one the
  // costs of every candidate's footprint would give.
  const auto cheapest = [&]() {
    for (;;) {
      int idx = -1;
      double c_idx = kInf;
      for (int i = 0; i < PlannerConfig::kCandidates; ++i) {
        if (sc->cost[i] < c_idx) {
          c_idx = sc->cost[i];
          idx = i;
        }
      }
      if (idx < 0 || !unresolved(idx / K)) return idx;
      const int k = idx / K;
      resolve(k);
      for (int q = 0; q < K; ++q) sc->cost[k * K + q] = sc->feasible(k) ? candidate_cost(k, q) : kInf;
    }
  };
  const int best = cheapest();
  if (opp.present) {
    mem->has_opp = true;
    mem->opp_x = opp.x;
    mem->opp_y = opp.y;
  }
  if (best < 0) {
    st.chosen = -1;
    if (stats) *stats = st;
    mem->speed = 0.0;  // nothing drivable: brake along the previous path (or straight ahead)
    if (!mem->has_plan) {
      for (int j = 0; j < N; ++j) {
        const double s = 2.0 * j / (N - 1);
        mem->px[j] = ex + cp * s;
        mem->py[j] = ey + sp * s;
        mem->ps[j] = s;
      }
      mem->has_plan = true;
    }
    return PlanStatus::kNoFeasibleCandidate;
  }
  // Closed-loop check of the cheapest candidates: simulate the car tracking each (same vehicle
  // model and tracker, from the current state) and take the first whose footprint stays off the
  // walls over the verification horizon. Tracking lag and slip are what end races, not the paths.
  int chosen = -1;
  PlannerMemory trial = *mem;
  for (int attempt = 0; attempt < config_.verify_candidates && best >= 0; ++attempt) {
    // The attempt-th cheapest finite candidate.
    const int idx = cheapest();
    if (idx < 0) break;
    SetChoice(agent, *sc, idx, &trial);
    if (VerifyTracking(ego, trial, opp, ovx, ovy)) {
      chosen = idx;
      break;
    }
    sc->cost[idx] = kInf;  // rejected by the closed-loop check
    ++st.verify_rejections;
  }
  if (chosen < 0 && best >= 0 && config_.verify_candidates > 0) {
    st.chosen = -1;
    if (stats) *stats = st;
    mem->speed = 0.0;
    return PlanStatus::kNoFeasibleCandidate;
  }
  if (chosen < 0) chosen = best;
  st.chosen = chosen;
  st.chosen_cost = chosen >= 0 ? sc->cost[chosen] : kInf;
  if (stats) *stats = st;
  SetChoice(agent, *sc, chosen, mem);
  return PlanStatus::kOk;
}

void LatticePlanner::SetChoice(const AgentParams& agent, const PlannerScratch& sc, int idx,
                               PlannerMemory* mem) const {
  constexpr int C = PlannerConfig::kCols, K = PlannerConfig::kSpeeds, N = PlannerConfig::kSamples;
  const int k = idx / K, q = idx % K;
  mem->has_plan = true;
  mem->chosen_col = k % C;
  mem->speed = agent.gamma() * config_.speed_scales[q] * sc.v_goal[k];
  // The tyres bound the speed on the chosen path: v^2 max|kappa| <= fraction * mu g.
  const double a_lat_max = config_.lateral_accel_fraction * vehicle_.mu * vehicle_.g;
  if (sc.max_kappa[k] > 1e-9) mem->speed = std::min(mem->speed, std::sqrt(a_lat_max / sc.max_kappa[k]));
  for (int j = 0; j < N; ++j) {
    mem->px[j] = sc.x[k][j];
    mem->py[j] = sc.y[k][j];
    mem->ps[j] = sc.length[k] * j / (N - 1);
  }
}

bool LatticePlanner::VerifyTracking(const VehicleState& ego, const PlannerMemory& trial,
                                    const OpponentObservation& opp, double ovx, double ovy) const {
  // Only a car ahead is an obstacle to check against: braking for one closing from behind
  // (predicted at constant velocity) is what causes the rear-end collision.
  const bool opp_ahead = opp.present && config_.verify_opponent &&
                         (opp.x - ego[kX]) * std::cos(ego[kPsi]) + (opp.y - ego[kY]) * std::sin(ego[kPsi]) > 0.0;
  VehicleState x = ego;
  const int steps = config_.verify_steps;
  for (int i = 1; i <= steps; ++i) {
    const CarCommand cmd = Track(x, trial);
    StepRk4(&x, CommandToInput(cmd.steer, cmd.speed, x, vehicle_), config_.dt, vehicle_);
    if (i % 5 == 0 || i == steps) {
      const OrientedBox box{x[kX], x[kY], x[kPsi], vehicle_.length, vehicle_.width};
      if (BoxHitsMap(track_->map(), box)) return false;
      if (opp_ahead) {
        const double t = i * config_.dt;
        const double grow = 2.0 * config_.opponent_margin;
        if (BoxesOverlap(box, OrientedBox{opp.x + ovx * t, opp.y + ovy * t, opp.yaw, vehicle_.length + grow,
                                          vehicle_.width + grow})) {
          return false;
        }
      }
    }
  }
  return true;
}

CarCommand LatticePlanner::Track(const VehicleState& ego, const PlannerMemory& mem) const {
  CarCommand cmd;
  if (!mem.has_plan) return cmd;
  constexpr int N = PlannerConfig::kSamples;
  const double c = std::cos(ego[kPsi]), s = std::sin(ego[kPsi]);
  const double rx = ego[kX] - vehicle_.lr * c, ry = ego[kY] - vehicle_.lr * s;
  const double v = std::max(0.0, ego[kV]);
  const double ld = std::clamp(config_.track_lookahead_min + config_.track_lookahead_gain * v,
                               config_.track_lookahead_min, config_.track_lookahead_max);
  const double sigma = OpenPathProject(mem.px.data(), mem.py.data(), mem.ps.data(), N, rx, ry);
  double gx, gy;
  int seg = 0;
  OpenPathPoint(mem.px.data(), mem.py.data(), mem.ps.data(), N, sigma + ld, &seg, &gx, &gy);
  const double dx = gx - rx, dy = gy - ry;
  const double ly = -s * dx + c * dy;
  const double d2 = std::max(dx * dx + dy * dy, 1e-6);
  cmd.steer = std::clamp(std::atan(vehicle_.wheelbase() * 2.0 * ly / d2), vehicle_.s_min, vehicle_.s_max);
  cmd.speed = mem.speed;
  return cmd;
}

CarCommand LatticePlanner::Act(const AgentParams& agent, const VehicleState& ego,
                               const OpponentObservation& opp, PlannerMemory* mem,
                               PlannerScratch* scratch, PlanStats* stats) const {
  if (mem->steps % config_.replan_every == 0) Plan(agent, ego, opp, mem, scratch, stats);
  ++mem->steps;
  return Track(ego, *mem);
}

}  // namespace gtos
