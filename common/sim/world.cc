#include "common/sim/world.h"

#include <cmath>
#include <string>
#include <type_traits>

#include "common/core/error.h"

namespace gtos {

static_assert(std::is_trivially_copyable_v<WorldState>, "WorldState must be a plain value");

const char* CollisionKindName(CollisionKind kind) {
  switch (kind) {
    case CollisionKind::kNone: return "none";
    case CollisionKind::kWall: return "wall";
    case CollisionKind::kCar: return "car";
  }
  return "?";
}

void WorldOptions::Validate() const {
  if (!(dt > 0.0 && dt <= 0.1)) throw Error("world: 'dt' must be in (0, 0.1] s");
  lidar.Validate();
}

World::World(const TrackModel& track, const VehicleParams& params, const WorldOptions& options)
    : track_(&track), params_(params), options_(options), lidar_(options.lidar) {
  params_.Validate();
  options_.Validate();
  scans_.assign(static_cast<std::size_t>(kMaxCars) * lidar_.beams(), 0.0f);
  ttc_scratch_.assign(static_cast<std::size_t>(lidar_.beams()), 0.0f);
  scan_step_.fill(-1);
}

OrientedBox World::Footprint(int car) const {
  const VehicleState& x = state_.cars[car].x;
  return OrientedBox{x[kX], x[kY], x[kPsi], params_.length, params_.width};
}

void World::Reset(std::span<const CarStart> starts, std::uint64_t seed) {
  const int n = static_cast<int>(starts.size());
  if (n < 1 || n > kMaxCars) {
    throw Error("world: between 1 and " + std::to_string(kMaxCars) + " cars, got " + std::to_string(n));
  }
  state_ = WorldState{};
  state_.num_cars = n;
  const ClosedPolyline& ref = track_->reference();
  for (int i = 0; i < n; ++i) {
    const CarStart& st = starts[i];
    if (!std::isfinite(st.x) || !std::isfinite(st.y) || !std::isfinite(st.yaw) || !std::isfinite(st.v)) {
      throw Error("world: start of car " + std::to_string(i) + " is not finite");
    }
    if (!track_->InCorridor(st.x, st.y)) {
      throw Error("world: start of car " + std::to_string(i) + " at (" + std::to_string(st.x) + ", " +
                  std::to_string(st.y) + ") is outside the drivable corridor of track '" +
                  track_->name() + "' (pick a point between the boundary lines)");
    }
    CarState& c = state_.cars[i];
    c.x = VehicleState{};
    c.x[kX] = st.x;
    c.x[kY] = st.y;
    c.x[kPsi] = st.yaw;
    c.x[kV] = st.v;
    c.noise_seed = DeriveSeed(seed, static_cast<std::uint64_t>(i));
    const FrenetPoint f = ref.Project(st.x, st.y);
    c.s = f.s;
    c.segment = f.segment;
    c.lateral = f.d;
  }
  for (int i = 0; i < n; ++i) {
    if (BoxHitsMap(track_->map(), Footprint(i))) {
      throw Error("world: car " + std::to_string(i) + " starts touching a wall of track '" +
                  track_->name() + "' (move the start away from the boundary)");
    }
    for (int j = i + 1; j < n; ++j) {
      if (BoxesOverlap(Footprint(i), Footprint(j))) {
        throw Error("world: cars " + std::to_string(i) + " and " + std::to_string(j) +
                    " start overlapping (separate their start poses)");
      }
    }
  }
  scan_step_.fill(-1);
}

void World::Restore(const WorldState& s) {
  state_ = s;
  scan_step_.fill(-1);
}

void World::Step(std::span<const CarCommand> commands, StepEvents* events) {
  GTOS_CHECK(static_cast<int>(commands.size()) == state_.num_cars, "one command per car");
  if (events) *events = StepEvents{};
  const double dt = options_.dt;
  const double t0 = state_.time;
  for (int i = 0; i < state_.num_cars; ++i) {
    CarState& c = state_.cars[i];
    if (c.crashed) continue;
    const double target = c.delay.Push(commands[i].steer, params_.steer_delay_steps);
    const VehicleInput u = CommandToInput(target, commands[i].speed, c.x, params_);
    StepRk4(&c.x, u, dt, params_);
  }
  state_.time = t0 + dt;
  ++state_.step;
  for (int i = 0; i < state_.num_cars; ++i) {
    if (!state_.cars[i].crashed) UpdateProgress(&state_.cars[i], events, i, t0);
  }
  DetectCollisions(events);
}

void World::UpdateProgress(CarState* c, StepEvents* events, int index, double t0) {
  const ClosedPolyline& ref = track_->reference();
  const FrenetPoint f = ref.ProjectNear(c->x[kX], c->x[kY], c->segment);
  const double ds = ref.Delta(c->s, f.s);
  const double before = c->progress;
  c->progress += ds;
  c->s = f.s;
  c->segment = f.segment;
  c->lateral = f.d;
  const double lap = ref.length();
  while (c->progress >= (c->laps + 1) * lap) {
    const double target = (c->laps + 1) * lap;
    const double frac = ds > 0.0 ? (target - before) / ds : 1.0;
    const double t_cross = t0 + frac * options_.dt;
    c->last_lap_time = t_cross - c->last_lap_end;
    c->last_lap_end = t_cross;
    ++c->laps;
    if (events) {
      events->lap_completed[index] = true;
      events->lap_time[index] = c->last_lap_time;
    }
  }
}

void World::MarkCrash(int i, CollisionKind kind, int other, StepEvents* events) {
  CarState& c = state_.cars[i];
  if (c.collision == CollisionKind::kNone) {
    c.collision = kind;
    c.collided_with = other;
    c.collision_time = state_.time;
    if (events) events->collided[i] = true;
  }
  if (options_.stop_on_collision && !c.crashed) {
    c.crashed = true;
    c.x[kV] = 0.0;
    c.x[kPsiDot] = 0.0;
    c.x[kBeta] = 0.0;
  }
}

void World::DetectCollisions(StepEvents* events) {
  const int n = state_.num_cars;
  std::array<OrientedBox, kMaxCars> boxes;
  for (int i = 0; i < n; ++i) boxes[i] = Footprint(i);
  for (int i = 0; i < n; ++i) {
    if (state_.cars[i].crashed) continue;
    if (BoxHitsMap(track_->map(), boxes[i])) MarkCrash(i, CollisionKind::kWall, -1, events);
  }
  for (int i = 0; i < n; ++i) {
    for (int j = i + 1; j < n; ++j) {
      if (state_.cars[i].crashed && state_.cars[j].crashed) continue;
      if (BoxesOverlap(boxes[i], boxes[j])) {
        MarkCrash(i, CollisionKind::kCar, j, events);
        MarkCrash(j, CollisionKind::kCar, i, events);
      }
    }
  }
}

std::span<const float> World::ScanBeams(int car, int first, int last) {
  GTOS_CHECK(car >= 0 && car < state_.num_cars, "car index");
  GTOS_CHECK(0 <= first && first <= last && last <= lidar_.beams(), "beam range");
  const std::size_t nb = static_cast<std::size_t>(lidar_.beams());
  std::span<float> out(scans_.data() + static_cast<std::size_t>(car) * nb, nb);
  if (scan_step_[car] == state_.step && scan_first_[car] <= first && last <= scan_last_[car]) return out;
  const VehicleState& x = state_.cars[car].x;
  lidar_.ScanMapBeams(track_->map(), x[kX], x[kY], x[kPsi], first, last, out);
  std::array<OrientedBox, kMaxCars> others;
  int k = 0;
  for (int j = 0; j < state_.num_cars; ++j) {
    if (j != car) others[k++] = Footprint(j);
  }
  lidar_.CastBoxesBeams(x[kX], x[kY], x[kPsi], std::span<const OrientedBox>(others.data(), k), first, last, out);
  lidar_.AddNoiseBeams(DeriveSeed(state_.cars[car].noise_seed, static_cast<std::uint64_t>(state_.step)), first,
                       last, out);
  scan_step_[car] = state_.step;
  scan_first_[car] = first;
  scan_last_[car] = last;
  return out;
}

double World::TimeToCollision(int car, double tau_max) {
  GTOS_CHECK(car >= 0 && car < state_.num_cars, "car index");
  const VehicleState& x = state_.cars[car].x;
  std::array<OrientedBox, kMaxCars> others;
  int k = 0;
  for (int j = 0; j < state_.num_cars; ++j) {
    if (j != car) others[k++] = Footprint(j);
  }
  return lidar_.MinTimeToCollision(track_->map(), x[kX], x[kY], x[kPsi], x[kV],
                                   std::span<const OrientedBox>(others.data(), k),
                                   DeriveSeed(state_.cars[car].noise_seed, static_cast<std::uint64_t>(state_.step)),
                                   tau_max, ttc_scratch_);
}

}  // namespace gtos
