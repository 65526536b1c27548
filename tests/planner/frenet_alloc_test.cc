// The Frenet planner's plan-track-step loop allocates nothing (malloc and the global operator new
// counted, tests/support/alloc_counter.h).
#include <gtest/gtest.h>

#include "common/planner/frenet_planner.h"
#include "common/planner/race_setup.h"
#include "common/planner/rollout.h"
#include "tests/support/alloc_counter.h"
#include "tests/support/test_paths.h"

namespace gtos {
namespace {

// Two Frenet cars on Spielberg, each seeing the other, planning at 20 Hz, tracking and stepping
// for 20 s: allocations are counted (they must stay 0) after one warm-up step.
TEST(FrenetAllocationTest, PlanTrackAndStepAllocateNothing) {
  const TrackModel track = TrackModel::Load(testing::TrackDir("Spielberg"));
  const VehicleParams vp;
  const RaceLine line = FrenetLine(track, vp);
  const FrenetPlanner planner(track, line, vp);
  World world(track, vp);
  const CarStart starts[2] = {Race::OnLine(line, 0.0, 0.0, 2.0), Race::OnLine(line, 5.0, 0.0, 2.0)};
  world.Reset(starts, 1);
  FrenetMemory mem[2];
  FrenetScratch scratch;
  CarCommand cmd[2];
  int plans = 0;
  auto step = [&] {
    for (int i = 0; i < 2; ++i) {
      const VehicleState& o = world.state().cars[1 - i].x;
      const OpponentObservation opp{true, o[kX], o[kY], o[kPsi]};
      FrenetStats st;
      st.checked = 0;
      cmd[i] = planner.Act(world.state().cars[i].x, opp, &mem[i], &scratch, &st);
      plans += st.checked > 0;
    }
    world.Step(cmd);
  };
  step();
  testing::StartCountingAllocations();
  for (int k = 0; k < 2000; ++k) step();
  EXPECT_EQ(testing::StopCountingAllocations(), 0);
  EXPECT_GT(plans, 700);  // 2 cars x 20 Hz x 20 s
  EXPECT_GT(world.state().cars[0].progress, 50.0);
  EXPECT_EQ(world.state().cars[0].collision, CollisionKind::kNone);
  EXPECT_EQ(world.state().cars[1].collision, CollisionKind::kNone);
}

}  // namespace
}  // namespace gtos
