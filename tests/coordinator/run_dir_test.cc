#include "coordinator/run_dir.h"

#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "common/core/error.h"
#include "common/io/sha256.h"
#include "common/stages/synthesize.h"
#include "tests/support/test_paths.h"

namespace gtos::coord {
namespace {

using config::LoadConfig;
using config::RunConfig;

TEST(RunDirTest, RunDirRecordsTheConfigAndRefusesAnother) {
  const auto dir = testing::MakeTempDir("coord-config") / "run";
  RunConfig c;
  c.Get<stages::SynthesizeSection>().population = 10;
  PrepareRunDir(c, dir);
  const RunConfig back = LoadConfig(dir / "config.yaml");
  EXPECT_TRUE(back == c);
  std::ifstream in(dir / "config.sha256");
  std::string hash;
  in >> hash;
  EXPECT_EQ(hash, io::Sha256File(dir / "config.yaml"));
  EXPECT_NO_THROW(PrepareRunDir(c, dir));  // the same config again: fine (resume)
  RunConfig other = c;
  other.run.seed = 2;
  EXPECT_THROW(PrepareRunDir(other, dir), Error);
}

TEST(RunDirTest, RunIdIsStableForOneDirectoryAndConfig) {
  RunConfig c;
  const std::string a = DefaultRunId(c, "/tmp/gtos/run-a"), b = DefaultRunId(c, "/tmp/gtos/run-a/");
  EXPECT_EQ(a, b);
  EXPECT_EQ(a.size(), 16u);
  EXPECT_NE(a, DefaultRunId(c, "/tmp/gtos/run-b"));
  c.run.seed = 2;
  EXPECT_NE(a, DefaultRunId(c, "/tmp/gtos/run-a"));
}

}  // namespace
}  // namespace gtos::coord
