// The job store keys results by the inputs they are a function of (issue 25): a job reopened
// with a changed track file, population or results-semantics version discards its stored
// results (and says what changed); an edited result, one moved to another task, or one stored
// under other inputs is refused on resume; a store path that is not a regular SQLite file is
// refused before anything is written. Real SQLite files in a temporary folder.
#include "coordinator/job_store.h"

#include <gtest/gtest.h>
#include <sqlite3.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include "common/core/error.h"
#include "common/io/sha256.h"
#include "tests/support/test_paths.h"

namespace gtos::coord {
namespace {
namespace fs = std::filesystem;

void Write(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << text;
}

// A job over a track folder's two files and a population, as the stages make them.
struct Fixture {
  fs::path dir = testing::MakeTempDir("job-store");
  fs::path track = dir / "Spielberg", population = dir / "population.csv";
  std::vector<std::string> payloads = {"task-0", "task-1", "task-2"};
  std::string spec = R"({"config":"run: {seed: 5}"})";
  Fixture() {
    Write(track / "Spielberg_map.yaml", "resolution: 0.05\n");
    Write(track / "Spielberg_raceline.csv", "0,0,1\n1,0,1\n");
    Write(population, "id,theta\n0,1\n");
  }
  jobs::JobSpec Job() const {
    jobs::JobSpec j;
    j.run_id = "r";
    j.job_id = "r/enumerate/0";
    j.kind = "enumerate.subtree";
    j.spec = spec;
    j.assets = jobs::TrackAssets(track);
    j.assets.push_back(jobs::FileAsset("population.csv", population));
    return j;
  }
  // A store at dir/jobs.sqlite with the job and a result for every task, closed again.
  fs::path Stored() {
    const fs::path db = dir / "jobs.sqlite";
    JobStore s(db);
    s.OpenJob(Job(), payloads);
    Fill(s);
    return db;
  }
  // Stores a result for every task.
  void Fill(JobStore& s) {
    const jobs::JobSpec j = Job();
    for (std::uint32_t t = 0; t < payloads.size(); ++t) {
      const std::string r = "result-" + std::to_string(t);
      ASSERT_TRUE(s.StoreResult(j.job_id, t, r, io::Sha256Hex(r), "w1", 1));
    }
  }
};

void Sql(const fs::path& db, const std::string& sql) {
  sqlite3* h = nullptr;
  ASSERT_EQ(sqlite3_open(db.c_str(), &h), SQLITE_OK);
  char* err = nullptr;
  const int rc = sqlite3_exec(h, sql.c_str(), nullptr, nullptr, &err);
  const std::string msg = err != nullptr ? err : "";
  sqlite3_free(err);
  sqlite3_close(h);
  ASSERT_EQ(rc, SQLITE_OK) << msg;
}

TEST(JobStoreTest, SameInputsResume) {
  Fixture f;
  const fs::path db = f.dir / "jobs.sqlite";
  {
    JobStore s(db);
    const OpenedJob o = s.OpenJob(f.Job(), f.payloads);
    EXPECT_FALSE(o.existed);
    f.Fill(s);
  }
  JobStore s(db);
  const OpenedJob o = s.OpenJob(f.Job(), f.payloads);
  EXPECT_TRUE(o.existed);
  EXPECT_FALSE(o.recomputed);
  const auto r = s.Results(f.Job().job_id, 3);
  ASSERT_EQ(r.size(), 3u);
  EXPECT_EQ(r.at(2), "result-2");
}

// One input kind changed between start and resume: the stored results are not reused.
void ExpectRecomputed(Fixture& f, const std::function<void()>& change, const std::string& what) {
  const fs::path db = f.Stored();
  change();
  JobStore s(db);
  const OpenedJob o = s.OpenJob(f.Job(), f.payloads);
  EXPECT_TRUE(o.recomputed);
  EXPECT_EQ(o.discarded, 3);
  EXPECT_NE(o.changed.find(what), std::string::npos) << o.changed;
  EXPECT_TRUE(s.Results(f.Job().job_id, 3).empty());
  EXPECT_EQ(s.CountResultRows(f.Job().job_id), 0);
  // The new results are stored under the new inputs and resume from there.
  f.Fill(s);
  EXPECT_EQ(s.Results(f.Job().job_id, 3).size(), 3u);
}

TEST(JobStoreTest, ATrackFileChangedIsRecomputed) {
  Fixture f;
  ExpectRecomputed(f, [&] { Write(f.track / "Spielberg_raceline.csv", "0,0,1\n1,0,2\n"); },
                   "asset 'track/Spielberg/Spielberg_raceline.csv' changed");
}

TEST(JobStoreTest, ThePopulationChangedIsRecomputed) {
  Fixture f;
  ExpectRecomputed(f, [&] { Write(f.population, "id,theta\n0,2\n"); }, "asset 'population.csv' changed");
}

TEST(JobStoreTest, AnotherResultsSemanticsVersionIsRecomputed) {
  Fixture f;
  // A store written by a build of another results-semantics version (as an older build wrote it).
  ExpectRecomputed(f, [&] { Sql(f.dir / "jobs.sqlite", "UPDATE jobs SET semantics = 0, inputs_sha256 = 'old'"); },
                   "results-semantics version changed from 0 to " + std::to_string(jobs::kResultsSemanticsVersion));
}

TEST(JobStoreTest, AnotherConfigSectionIsRecomputed) {
  Fixture f;
  ExpectRecomputed(f, [&] { f.spec = R"({"config":"run: {seed: 6}"})"; }, "its spec (the run's config section) changed");
}

TEST(JobStoreTest, AnEditedResultIsRefusedEvenWithItsShaRecomputed) {
  Fixture f;
  const fs::path db = f.Stored();
  const std::string forged = "forged";
  Sql(db, "UPDATE results SET result = CAST('forged' AS BLOB), sha256 = '" + io::Sha256Hex(forged) + "' WHERE task_id = 1");
  JobStore s(db);
  s.OpenJob(f.Job(), f.payloads);
  try {
    s.Results(f.Job().job_id, 3);
    FAIL() << "an edited result was trusted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("task 1 does not match its seal"), std::string::npos) << e.what();
  }
}

TEST(JobStoreTest, AResultMovedToAnotherTaskIsRefused) {
  Fixture f;
  const fs::path db = f.Stored();
  Sql(db, "DELETE FROM results WHERE task_id = 2; UPDATE results SET task_id = 2 WHERE task_id = 0");
  JobStore s(db);
  s.OpenJob(f.Job(), f.payloads);
  EXPECT_THROW(s.Results(f.Job().job_id, 3), Error);
}

TEST(JobStoreTest, APathThatIsNoSqliteFileIsRefusedBeforeAnythingIsWritten) {
  const fs::path dir = testing::MakeTempDir("job-store-path");
  auto refused = [](const fs::path& p, const std::string& why) {
    try {
      JobStore::CheckPath(p);
      ADD_FAILURE() << p << " accepted";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(p.string() + ": the job store " + why), std::string::npos) << e.what();
    }
  };
  fs::create_directories(dir / "folder.sqlite");
  refused(dir / "folder.sqlite", "is a directory");
  fs::create_symlink(dir / "loop.sqlite", dir / "loop.sqlite");
  refused(dir / "loop.sqlite", "is a symbolic link that does not resolve");
  Write(dir / "junk.sqlite", "this is not a database, but long enough\n");
  refused(dir / "junk.sqlite", "is not an SQLite database");
  EXPECT_THROW(JobStore(dir / "folder.sqlite"), Error);
  EXPECT_NO_THROW(JobStore::CheckPath(dir / "absent.sqlite"));
  EXPECT_FALSE(fs::exists(dir / "absent.sqlite"));
}

TEST(JobStoreTest, AStoreOfAnotherSchemaIsRefusedUntouched) {
  const fs::path dir = testing::MakeTempDir("job-store-schema");
  const fs::path db = dir / "jobs.sqlite";
  Sql(db, "CREATE TABLE meta (key TEXT PRIMARY KEY, value TEXT NOT NULL); INSERT INTO meta VALUES ('schema_version', '1')");
  const std::string before = io::Sha256File(db);
  try {
    JobStore s(db);
    FAIL() << "a store of schema 1 was opened";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("job store schema version 1, this build reads 2 (use a new --run-dir)"),
              std::string::npos) << e.what();
  }
  EXPECT_EQ(io::Sha256File(db), before);
  EXPECT_FALSE(fs::exists(dir / "jobs.sqlite-wal"));
  fs::create_directories(dir / "other.sqlite-wal");  // SQLite's own files beside it are checked too
  EXPECT_THROW(JobStore::CheckPath(dir / "other.sqlite"), Error);
}

}  // namespace
}  // namespace gtos::coord
