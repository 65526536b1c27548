// A track folder gets its real name however it is spelled (issue 25): "DIR/", "DIR/." and
// "DIR/../DIR/" name the folder DIR, so the race stage writes race_<name>/ and figures
// figures/race_<name>_*.png, never race_/ and figures/race__*.
#include <gtest/gtest.h>

#include <filesystem>

#include "common/config/run_config.h"
#include "common/core/error.h"
#include "common/jobs/job.h"
#include "coordinator/race_stage.h"
#include "tests/support/test_paths.h"

namespace gtos::coord {
namespace {
namespace fs = std::filesystem;

TEST(TrackNameTest, ATrailingSlashKeepsTheName) {
  const fs::path osch = testing::TracksDir() / "Oschersleben";
  for (const std::string& spelled : {osch.string(), osch.string() + "/", osch.string() + "//", osch.string() + "/.",
                                    (osch / ".." / "Oschersleben").string() + "/"}) {
    EXPECT_EQ(config::TrackFolderName(spelled), "Oschersleben") << spelled;
    config::RunConfig c;
    EXPECT_EQ(RaceStageFolder(c, spelled), "race_Oschersleben") << spelled;
    const fs::path resolved = config::ResolveTrack(spelled, testing::TracksDir().parent_path());
    EXPECT_EQ(resolved.filename(), "Oschersleben") << spelled;
    // The job's asset folder (what the workers see) carries the same name.
    EXPECT_EQ(jobs::TrackAssets(resolved).front().name.rfind("track/Oschersleben/", 0), 0u) << spelled;
  }
  // A shipped track by name, with a slash.
  EXPECT_EQ(config::ResolveTrack("Spielberg/", testing::TracksDir().parent_path()).filename(), "Spielberg");
  EXPECT_THROW(config::ResolveTrack("", testing::TracksDir().parent_path()), Error);  // not deploy/tracks itself
}

}  // namespace
}  // namespace gtos::coord
