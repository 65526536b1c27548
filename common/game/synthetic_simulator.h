// An analytic SegmentSimulator for tests and benchmarks (no racing simulator): each car moves at
// a constant speed per segment, a closed-form function of both V's,
//   target_ego = base + w_agg·agg_e + w_int·agg_e·agg_o + w_res·res_e
//   target_opp = base + w_agg·agg_o − w_int·agg_e·agg_o + w_res·res_o
//   speed = momentum · previous speed + (1 − momentum) · target + noise · N(0, 1)
// (agg = v[0], res = v[1]; N from the snapshot's own seeded generator, so copies of a snapshot
// continue identically), progress += speed · seconds; a collision happens in a segment when
// agg_e + agg_o − res_e − res_o > collision_threshold. With momentum = noise = 0 the utility
// of a game is Σ_s seconds · (target_ego − target_opp) over its segments: an analytic game.
#pragma once

#include <limits>

#include "common/core/random.h"
#include "common/game/objective_game.h"

namespace gtos::game {

struct SyntheticSimulatorParams {
  double base_speed = 5.0;       // m/s
  double w_agg = 0.5;            // m/s per unit of f_agg
  double w_interaction = 1.0;    // m/s per unit of agg_e·agg_o
  double w_res = -0.2;           // m/s per unit of f_res
  double momentum = 0.0;         // [0, 1)
  double noise = 0.0;            // m/s
  double collision_threshold = std::numeric_limits<double>::infinity();
  double start_gap = 0.0;        // the opponent starts this far ahead (m)
  std::uint64_t seed = 1;
};

class SyntheticSegmentSimulator {
 public:
  struct Snapshot {
    double s_ego = 0.0, s_opp = 0.0;
    double speed_ego = 0.0, speed_opp = 0.0;
    int segment = 0;
    Rng rng;
  };

  explicit SyntheticSegmentSimulator(SyntheticSimulatorParams p) : p_(p) {}

  Snapshot Start() const {
    Snapshot s;
    s.s_opp = p_.start_gap;
    s.speed_ego = s.speed_opp = p_.base_speed;
    s.rng = Rng(p_.seed);
    return s;
  }

  SegmentOutcome<Snapshot> Simulate(const Snapshot& from, const ObjectivePoint& ve, const ObjectivePoint& vo,
                                    double seconds) {
    ++calls_;
    SegmentOutcome<Snapshot> r;
    r.snapshot = from;
    Snapshot& s = r.snapshot;
    const double ae = ve.v[0], ao = vo.v[0], re = ve.v[1], ro = vo.v[1];
    const double te = p_.base_speed + p_.w_agg * ae + p_.w_interaction * ae * ao + p_.w_res * re;
    const double to = p_.base_speed + p_.w_agg * ao - p_.w_interaction * ae * ao + p_.w_res * ro;
    double se = p_.momentum * s.speed_ego + (1.0 - p_.momentum) * te;
    double so = p_.momentum * s.speed_opp + (1.0 - p_.momentum) * to;
    if (p_.noise > 0.0) {
      se += p_.noise * s.rng.Normal();
      so += p_.noise * s.rng.Normal();
    }
    s.speed_ego = se;
    s.speed_opp = so;
    s.s_ego += se * seconds;
    s.s_opp += so * seconds;
    ++s.segment;
    r.progress_ego = s.s_ego;
    r.progress_opp = s.s_opp;
    r.collision = ae + ao - re - ro > p_.collision_threshold;
    return r;
  }

  long calls() const { return calls_; }

 private:
  SyntheticSimulatorParams p_;
  long calls_ = 0;
};

static_assert(SegmentSimulator<SyntheticSegmentSimulator>);

}  // namespace gtos::game
