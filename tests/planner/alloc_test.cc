// The planning and stepping loop allocates nothing: malloc and the global operator new are
// counted (tests/support/alloc_counter.h) while a car plans (10 Hz), tracks and steps for 20 s,
// scans and the f_res time-to-collision step included.
#include <gtest/gtest.h>

#include "common/planner/race_setup.h"
#include "common/planner/rollout.h"
#include "tests/support/alloc_counter.h"
#include "tests/support/test_paths.h"

namespace gtos {
namespace {

TEST(AllocationTest, PlanTrackStepAndScanAllocateNothing) {
  const TrackModel track = TrackModel::Load(testing::TrackDir("Spielberg"));
  const VehicleParams vp;
  const RaceLine line = PlannerLine(track, vp);
  const SpiralLut& lut = SharedSpiralLut(testing::TestLutPath());
  const LatticePlanner planner(track, line, lut, vp);
  World world(track, vp);
  const CarStart starts[2] = {Race::OnLine(line, 0.0, 0.0, 2.0), Race::OnLine(line, 5.0, 0.0, 2.0)};
  world.Reset(starts, 1);
  const AgentParams agent = LoadAgentParams(std::filesystem::path(GTOS_DEPLOY_DIR) / "agents" / "default.yaml");
  PlannerMemory mem[2];
  PlannerScratch scratch;
  CarCommand cmd[2];
  double ttc = 0.0;
  auto step = [&] {
    for (int i = 0; i < 2; ++i) {
      const VehicleState& o = world.state().cars[1 - i].x;
      const OpponentObservation opp{true, o[kX], o[kY], o[kPsi]};
      cmd[i] = planner.Act(agent, world.state().cars[i].x, opp, &mem[i], &scratch);
    }
    world.Step(cmd);
    world.Scan(0);
    world.Scan(1);
    ttc += world.TimeToCollision(0, 10.0) + world.TimeToCollision(1, 10.0);
  };
  step();  // warm-up (first use of static tables)
  testing::StartCountingAllocations();
  for (int k = 0; k < 2000; ++k) step();
  EXPECT_EQ(testing::StopCountingAllocations(), 0);
  EXPECT_GT(world.state().cars[0].progress, 50.0);
  EXPECT_GT(ttc, 0.0);
}

}  // namespace
}  // namespace gtos
