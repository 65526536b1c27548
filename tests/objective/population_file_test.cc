// population.csv: one writer, one reader by column name; the reader gets the writer's doubles
// back bit for bit and refuses a malformed file with one line naming it.
#include "common/objective/population_file.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "common/core/csv.h"
#include "common/core/error.h"
#include "common/io/atomic_file.h"
#include "tests/support/test_paths.h"

namespace gtos::objective {
namespace {

namespace fs = std::filesystem;

opt::Archive Sample() {
  opt::Archive a;
  for (int i = 0; i < 6; ++i) {
    opt::GenomeRecord r;
    r.generation = i / 3;
    r.index = i % 3;
    r.theta = {0.6 + 0.0625 * i, 1.0 + i, 10.0 - i, 4.0 / 3.0 + i, 5, 5, 2.5, 7};
    r.v = {-4.0 + i + 0.1, std::sqrt(0.05 + 0.01 * i)};  // not exactly representable in decimal
    r.crash_rate = i / 6.0;
    r.overtake_rate = 1.0 - i / 6.0;
    a.Add(r);
  }
  return a;
}

opt::PopulationSets Sets() {
  opt::PopulationSets s;
  s.pareto = {4, 5};
  s.near_optimal = {1, 2, 3, 4, 5};
  s.dpp = {{1, 4}, {2, 5}};
  return s;
}

std::string Error(const fs::path& f) {
  try {
    (void)ReadPopulation(f);
  } catch (const gtos::Error& e) {
    return e.what();
  }
  return "";
}

TEST(PopulationFileTest, RoundTripsExactly) {
  const fs::path f = testing::MakeTempDir("population") / "population.csv";
  const opt::Archive a = Sample();
  WritePopulationCsv(f, a, Sets());
  const Population p = ReadPopulation(f);
  ASSERT_EQ(p.archive.size(), a.size());
  for (int i = 0; i < a.size(); ++i) {
    EXPECT_EQ(p.archive[i].theta, a[i].theta);
    EXPECT_EQ(p.archive[i].v, a[i].v);
    EXPECT_EQ(p.archive[i].crash_rate, a[i].crash_rate);
    EXPECT_EQ(p.archive[i].overtake_rate, a[i].overtake_rate);
    EXPECT_EQ(p.archive[i].generation, a[i].generation);
    EXPECT_EQ(p.archive[i].index, a[i].index);
  }
  EXPECT_EQ(p.pareto, Sets().pareto);
  EXPECT_EQ(p.near_optimal, Sets().near_optimal);
  EXPECT_EQ(p.dpp1, (std::vector<int>{1, 4}));
  EXPECT_EQ(p.dpp2, (std::vector<int>{2, 5}));
}

TEST(PopulationFileTest, ColumnsAreFoundByName) {
  const fs::path dir = testing::MakeTempDir("population-order");
  WritePopulationCsv(dir / "a.csv", Sample(), Sets());
  // The same table with its columns reversed and a column of notes added: the same population.
  const NumericTable t = ReadNumericCsv(dir / "a.csv", CsvOptions{',', 0, true, true});
  std::string out;
  for (std::size_t c = t.columns; c-- > 0;) out += t.header[c] + ",";
  out += "extra\n";
  char buf[40];
  for (std::size_t r = 0; r < t.rows(); ++r) {
    for (std::size_t c = t.columns; c-- > 0;) {
      std::snprintf(buf, sizeof buf, "%.17g,", t.at(r, c));
      out += buf;
    }
    out += "42\n";
  }
  io::WriteFileAtomic(dir / "b.csv", out);
  const Population a = ReadPopulation(dir / "a.csv"), b = ReadPopulation(dir / "b.csv");
  for (int i = 0; i < a.archive.size(); ++i) {
    EXPECT_EQ(a.archive[i].theta, b.archive[i].theta);
    EXPECT_EQ(a.archive[i].v, b.archive[i].v);
  }
  EXPECT_EQ(a.dpp1, b.dpp1);
  EXPECT_EQ(a.near_optimal, b.near_optimal);
}

TEST(PopulationFileTest, RefusesMalformedFilesWithOneLine) {
  const fs::path dir = testing::MakeTempDir("population-bad");
  WritePopulationCsv(dir / "good.csv", Sample(), Sets());
  const std::string good = ReadFileText(dir / "good.csv");
  auto variant = [&](const std::string& name, const std::string& from, const std::string& to) {
    std::string s = good;
    const std::size_t at = s.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    s.replace(at, from.size(), to);
    io::WriteFileAtomic(dir / name, s);
    return dir / name;
  };
  const fs::path no_column = variant("no_column.csv", "w_al", "w_xx");
  EXPECT_NE(Error(no_column).find("no_column.csv: no column 'w_al' in the header"), std::string::npos) << Error(no_column);
  const fs::path bad_flag = variant("bad_flag.csv", ",1,1,0,1\n", ",1,1,0,2\n");
  EXPECT_NE(Error(bad_flag).find("must be 0 or 1"), std::string::npos) << Error(bad_flag);
  const fs::path out_of_box = variant("box.csv", "\n0,0,0,0.59999999999999998,", "\n0,0,0,1.5,");
  EXPECT_NE(Error(out_of_box).find("gamma = 1.5 is outside the planner's box"), std::string::npos) << Error(out_of_box);
  const fs::path bad_id = variant("id.csv", "\n1,0,1,", "\n7,0,1,");
  EXPECT_NE(Error(bad_id).find("ids must be 0, 1, 2"), std::string::npos) << Error(bad_id);
  opt::PopulationSets no_dpp = Sets();
  no_dpp.dpp.clear();
  WritePopulationCsv(dir / "no_dpp.csv", Sample(), no_dpp);
  EXPECT_NE(Error(dir / "no_dpp.csv").find("no P_DPP1 / P_DPP2 flags"), std::string::npos);
  EXPECT_NE(Error(dir / "missing.csv").find("missing.csv: not found"), std::string::npos);
  for (const char* f : {"no_column.csv", "bad_flag.csv", "box.csv", "id.csv", "no_dpp.csv"}) {
    EXPECT_EQ(Error(dir / f).find('\n'), std::string::npos) << f;
  }
}

}  // namespace
}  // namespace gtos::objective
