#include <gtest/gtest.h>

#include "common/control/solo_laps.h"
#include "tests/support/synthetic_track.h"
#include "tests/support/test_paths.h"

namespace gtos {
namespace {

void ExpectTwoCleanLaps(const TrackModel& track) {
  SoloLapsOptions o;
  o.laps = 2;
  const SoloLapsResult r = RunSoloLaps(track, VehicleParams{}, o);
  EXPECT_EQ(r.laps_completed, 2) << track.name();
  EXPECT_FALSE(r.collision) << track.name() << " at t=" << r.collision_time;
  ASSERT_EQ(r.lap_times.size(), 2u);
  // Each lap takes at least the followed line's own profile time, and not much more.
  for (double lt : r.lap_times) {
    EXPECT_GE(lt, 0.97 * r.line_profile_lap_time) << track.name();
    EXPECT_LE(lt, 1.25 * r.line_profile_lap_time) << track.name();
  }
}

TEST(SoloLapsTest, TwoCleanLapsOnEveryShippedTrack) {
  for (const char* name : {"Spielberg", "MoscowRaceway", "Monza", "Oschersleben"}) {
    ExpectTwoCleanLaps(TrackModel::Load(testing::TrackDir(name)));
  }
}

TEST(SoloLapsTest, TwoCleanLapsOnUnseenTracksInTheSameFormat) {
  const auto dir = testing::MakeTempDir("solo");
  testing::SyntheticTrackSpec a;
  a.name = "Lobes";
  ExpectTwoCleanLaps(TrackModel::Load(testing::WriteSyntheticTrack(dir, a)));
  ExpectTwoCleanLaps(TrackModel::Load(testing::WriteSyntheticTrack(dir, testing::UnseenNoLineSpec())));
}

}  // namespace
}  // namespace gtos
