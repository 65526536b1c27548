#include "common/planner/rollout.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "common/core/error.h"

namespace gtos {

double StepTimeToCollision(const Lidar& lidar, std::span<const float> ranges, double v, double tau_max) {
  if (!(v > 0.0)) return tau_max;
  // Only the forward beams (cos > 0) can have rdot > 0. Eight independent running minima (a
  // minimum does not depend on the order of its terms), so the loop vectorizes.
  constexpr int L = 8;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const int b0 = lidar.forward_begin(), b1 = lidar.forward_end();
  double m[L];
  for (double& x : m) x = tau_max;
  int b = b0;
  for (; b + L <= b1; b += L) {
    for (int l = 0; l < L; ++l) {
      const double rdot = v * lidar.BeamCos(b + l);
      const double t = rdot > 0.0 ? static_cast<double>(ranges[static_cast<std::size_t>(b + l)]) / rdot : kInf;
      m[l] = t < m[l] ? t : m[l];
    }
  }
  double tmin = tau_max;
  for (; b < b1; ++b) {
    const double rdot = v * lidar.BeamCos(b);
    if (rdot > 0.0) tmin = std::min(tmin, ranges[static_cast<std::size_t>(b)] / rdot);
  }
  for (double x : m) tmin = std::min(tmin, x);
  return tmin;
}

double LidarTimeToCollision(World* world, int car, double tau_max) { return world->TimeToCollision(car, tau_max); }

void RolloutConfig::Validate() const {
  if (!(duration > 0.0 && duration <= 3600.0)) throw Error("rollout: 'duration' must be in (0, 3600] s");
  if (!(tau_max > 0.0)) throw Error("rollout: 'tau_max' must be > 0");
  if (record_every < 0) throw Error("rollout: 'record_every' must be >= 0");
  if (stop_after_laps < 0) throw Error("rollout: 'stop_after_laps' must be >= 0");
  for (int i = 0; i < kMaxCars; ++i) {
    if (pursuit[static_cast<std::size_t>(i)] != nullptr && frenet[static_cast<std::size_t>(i)] != nullptr) {
      throw Error("rollout: car " + std::to_string(i) + " has both a pure pursuit and a Frenet planner");
    }
  }
}

Race::Race(const TrackModel& track, const RaceLine& line, const SpiralLut& lut,
           const VehicleParams& vehicle, const WorldOptions& world, const PlannerConfig& planner)
    : track_(&track), world_(track, vehicle, world), planner_(track, line, lut, vehicle, [&] {
        PlannerConfig p = planner;
        p.dt = world.dt;
        return p;
      }()) {}

CarStart Race::OnLine(const RaceLine& line, double s, double d, double v) {
  CarStart c;
  line.line.PointAt(s, &c.x, &c.y);
  c.yaw = line.line.HeadingAt(s);
  c.x -= std::sin(c.yaw) * d;
  c.y += std::cos(c.yaw) * d;
  c.v = v;
  return c;
}

RaceSnapshot Race::Start(std::span<const CarStart> starts, std::uint64_t seed) {
  world_.Reset(starts, seed);
  RaceSnapshot snap;
  snap.world = world_.Snapshot();
  const ClosedPolyline& ref = track_->reference();
  for (int i = 1; i < snap.world.num_cars; ++i) {
    snap.start_offset[i] = ref.Delta(snap.world.cars[0].s, snap.world.cars[i].s);
  }
  return snap;
}

RolloutResult Race::Run(const RaceSnapshot& from, std::span<const AgentParams> agents,
                        const RolloutConfig& config, const StepObserver& observer) {
  config.Validate();
  const int n = from.world.num_cars;
  if (static_cast<int>(agents.size()) != n) {
    throw Error("rollout: one agent per car needed (" + std::to_string(n) + " cars, " +
                std::to_string(agents.size()) + " agents)");
  }
  for (int i = 0; i < n; ++i) agents[i].Validate("rollout agent " + std::to_string(i));
  for (const FrenetPlanner* f : config.frenet) {
    if (f != nullptr && std::fabs(f->config().dt - world_.options().dt) > 1e-12) {
      throw Error("rollout: the Frenet planner's dt differs from the world's");
    }
  }
  RolloutResult res;
  RaceSnapshot snap = from;
  world_.Restore(snap.world);
  // An observer sees every candidate of each plan (videos draw them); the choices are the same.
  scratch_.evaluate_all = static_cast<bool>(observer);
  const double dt = world_.options().dt;
  const auto steps = static_cast<std::int64_t>(std::llround(config.duration / dt));
  std::array<double, kMaxCars> progress0{}, res_sum{};
  std::array<bool, kMaxCars> had_collision{};
  for (int i = 0; i < n; ++i) {
    progress0[i] = snap.world.cars[i].progress;
    had_collision[i] = snap.world.cars[i].collision != CollisionKind::kNone;
  }
  auto gap = [&](const WorldState& w) {
    return n < 2 ? 0.0 : (snap.start_offset[0] + w.cars[0].progress) - (snap.start_offset[1] + w.cars[1].progress);
  };
  double last_gap = gap(snap.world);
  std::array<CarCommand, kMaxCars> cmds{};
  const std::int64_t step0 = snap.world.step;
  std::int64_t k = 0;
  for (; k < steps; ++k) {
    const WorldState& w = world_.state();
    for (int i = 0; i < n; ++i) {
      OpponentObservation opp;
      if (n > 1) {
        const VehicleState& o = w.cars[1 - i].x;  // two-car races: the other car
        opp.present = true;
        opp.x = o[kX];
        opp.y = o[kY];
        opp.yaw = o[kPsi];
      }
      if (config.pursuit[static_cast<std::size_t>(i)] != nullptr) {
        cmds[i] = config.pursuit[static_cast<std::size_t>(i)]->Act(w.cars[i].x, &snap.pursuit[static_cast<std::size_t>(i)]);
        continue;
      }
      if (const FrenetPlanner* fp = config.frenet[static_cast<std::size_t>(i)]; fp != nullptr) {
        FrenetMemory& fm = snap.frenet[static_cast<std::size_t>(i)];
        const bool plans = fm.steps % fp->config().replan_every == 0;
        FrenetStats fs;
        cmds[i] = fp->Act(w.cars[i].x, opp, &fm, &frenet_scratch_, &fs);
        if (plans) {
          ++res.cars[i].plans;
          if (fs.fallback) ++res.cars[i].infeasible_plans;
        }
        continue;
      }
      PlanStats st;
      const bool plans = snap.planners[i].steps % planner_.config().replan_every == 0;
      cmds[i] = planner_.Act(agents[i], w.cars[i].x, opp, &snap.planners[i], &scratch_, &st);
      if (plans) {
        ++res.cars[i].plans;
        res.cars[i].unreachable_goals += st.unreachable;
        if (st.chosen < 0) ++res.cars[i].infeasible_plans;
      }
    }
    StepEvents ev;
    world_.Step(std::span<const CarCommand>(cmds.data(), n), &ev);
    bool laps_done = config.stop_after_laps > 0;
    for (int i = 0; i < n; ++i) {
      if (ev.lap_completed[i]) res.cars[i].lap_times.push_back(ev.lap_time[i]);
      if (world_.state().cars[i].laps < config.stop_after_laps) laps_done = false;
    }
    const WorldState& w2 = world_.state();
    const double t = w2.time;
    // LiDAR steps for f_res: at lidar_hz (k counts from the world's step 0, so segments chain).
    const std::int64_t abs_step = w2.step;
    bool lidar_now = true;
    if (config.lidar_hz > 0.0) {
      const double r = config.lidar_hz * dt;
      lidar_now = std::floor(static_cast<double>(abs_step) * r + 1e-9) !=
                  std::floor(static_cast<double>(abs_step - 1) * r + 1e-9);
    }
    if (lidar_now) {
      for (int i = 0; i < n; ++i) {
        res_sum[i] += LidarTimeToCollision(&world_, i, config.tau_max);
        ++res.cars[i].lidar_steps;
      }
    }
    const double g = gap(w2);
    if (n > 1 && ((last_gap < 0.0 && g >= 0.0) || (last_gap >= 0.0 && g < 0.0))) {
      const int by = g >= 0.0 ? 0 : 1;
      res.overtakes.push_back(Overtake{t, by});
      ++res.cars[by].overtakes;
    }
    last_gap = g;
    if (config.record_every > 0 && (abs_step - step0) % config.record_every == 0) {
      for (int i = 0; i < n; ++i) {
        const VehicleState& x = w2.cars[i].x;
        res.trajectories[i].push_back(PoseSample{t, x[kX], x[kY], x[kPsi], x[kV]});
      }
    }
    snap.world = w2;
    if (observer) observer(world_, snap, scratch_);
    bool collided = false;
    for (int i = 0; i < n; ++i) {
      if (!had_collision[i] && w2.cars[i].collision != CollisionKind::kNone) collided = true;
    }
    if ((collided && config.stop_at_collision) || laps_done) {
      ++k;
      break;
    }
  }
  res.time = static_cast<double>(k) * dt;
  snap.world = world_.Snapshot();
  for (int i = 0; i < n; ++i) {
    CarOutcome& c = res.cars[i];
    const CarState& cs = snap.world.cars[i];
    c.progress = cs.progress - progress0[i];
    if (!had_collision[i] && cs.collision != CollisionKind::kNone) {
      c.collision = true;
      c.collision_kind = cs.collision;
      c.collided_with = cs.collided_with;
      c.collision_time = cs.collision_time;
    }
    c.f_res = c.lidar_steps > 0 ? res_sum[i] / c.lidar_steps : config.tau_max;
  }
  if (n > 1) {
    res.cars[0].f_agg = res.cars[0].progress - res.cars[1].progress;
    res.cars[1].f_agg = -res.cars[0].f_agg;
  }
  res.gap_m = gap(snap.world);
  res.end = snap;
  return res;
}

}  // namespace gtos
