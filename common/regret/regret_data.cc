#include "common/regret/regret_data.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <set>

#include <nlohmann/json.hpp>

#include "common/core/error.h"
#include "common/core/random.h"
#include "common/io/json_file.h"
#include "common/io/npy.h"
#include "common/io/sha256.h"

namespace gtos::regret {
namespace fs = std::filesystem;
namespace {

constexpr const char* kSidecar = "regret_dataset.json";
constexpr int kMetaColumns = 6;
constexpr std::uint64_t kSplitStream = 3;

// One array of the sidecar's "files": checked against the sidecar and the expected dtype/columns.
// Every field's type is checked (io::JsonView): a wrong one is one line naming the field.
io::NpyArray ReadVerified(const fs::path& dir, const io::JsonView& files, const char* key, io::NpyDtype dtype,
                          std::int64_t cols, const std::string& sidecar) {
  if (!files.Has(key)) throw Error(sidecar + ": files." + key + " is missing");
  const io::JsonView e = files.Field(key, "object");
  const std::string name = e.String("file");
  const std::string sha = e.String("sha256");
  const io::JsonView shape = e.Field("shape", "array");
  if (shape.Size() != 2) throw Error(sidecar + ": files." + key + ".shape must have 2 entries");
  const std::int64_t rows0 = shape.At(0, "integer").Int(0, INT32_MAX);
  const std::int64_t cols0 = shape.At(1, "integer").Int(0, INT32_MAX);
  if (name.empty() || name.find('/') != std::string::npos || name == "." || name == "..") {
    throw Error(sidecar + ": files." + key + ".file must be a plain file name");
  }
  const fs::path path = dir / name;
  std::error_code ec;
  if (!fs::exists(path, ec)) throw Error(path.string() + ": not found (the dataset is incomplete; rerun the enumerate stage)");
  if (io::Sha256File(path) != sha) {
    throw Error(path.string() + ": SHA-256 differs from " + sidecar + " (the file changed after the dataset was written; rerun the enumerate stage)");
  }
  io::NpyArray a = io::ReadNpy(path);
  if (a.dtype != dtype) {
    throw Error(path.string() + ": dtype " + io::NpyDescr(a.dtype) + ", expected " + io::NpyDescr(dtype));
  }
  if (static_cast<std::int64_t>(a.rows) != rows0 || static_cast<std::int64_t>(a.cols) != cols0) {
    throw Error(path.string() + ": shape differs from the one in " + sidecar);
  }
  if (static_cast<std::int64_t>(a.cols) != cols) {
    throw Error(path.string() + ": " + std::to_string(a.cols) + " columns, expected " + std::to_string(cols));
  }
  return a;
}

template <class T>
std::vector<T> Values(const io::NpyArray& a) {
  std::vector<T> v(a.rows * a.cols);
  std::memcpy(v.data(), a.data.data(), v.size() * sizeof(T));
  return v;
}

template <class T>
void CheckFinite(const std::vector<T>& v, std::size_t cols, const fs::path& path) {
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (!std::isfinite(v[i])) {
      throw Error(path.string() + ": non-finite value at row " + std::to_string(i / cols) + ", column " +
                  std::to_string(i % cols) + " (the dataset is corrupt; rerun the enumerate stage)");
    }
  }
}

}  // namespace

RegretData LoadRegretData(const fs::path& dir_in) {
  std::error_code ec;
  const fs::path dir = fs::exists(dir_in / kSidecar, ec) ? dir_in : dir_in / "dataset";
  const fs::path side_path = dir / kSidecar;
  const std::string sidecar = side_path.string();
  if (!fs::exists(side_path, ec)) {
    throw Error(sidecar + ": not found (write the dataset with gtos-coordinator run --stages enumerate)");
  }
  // Strict JSON (io::ReadJsonFile): a regular file, no key twice; typed fields below.
  const nlohmann::json side_json = io::ReadJsonFile(side_path, "dataset sidecar");
  const io::JsonView side(side_json, sidecar);
  if (!side_json.is_object() || !side.Has("format") || !side_json["format"].is_string() ||
      side_json["format"] != "gtos-regret-dataset" || !side.Has("version") || !side_json["version"].is_number_integer() ||
      side_json["version"] != 1) {
    throw Error(sidecar + ": not a version-1 gtos-regret-dataset sidecar");
  }
  RegretData d;
  d.dir = dir;
  d.sidecar_sha256 = io::Sha256File(side_path);
  d.config_hash = side.Has("config_hash") ? side.String("config_hash") : std::string();
  const io::JsonView names = side.Field("features", "object").Field("names", "array");
  for (std::size_t i = 0; i < names.Size(); ++i) d.feature_names.push_back(names.At(i, "string").String());
  if (d.feature_names.size() > 4096) throw Error(sidecar + ": features.names lists more than 4096 features");
  if (d.feature_names.empty()) throw Error(sidecar + ": features.names is empty");
  const nlohmann::json no_files = nlohmann::json::object();
  const io::JsonView files = side.Has("files") ? side.Field("files", "object") : io::JsonView(no_files, sidecar, "files");
  const auto f = static_cast<std::int64_t>(d.feature_names.size());
  const io::NpyArray xa = ReadVerified(dir, files, "features", io::NpyDtype::kFloat32, f, sidecar);
  const io::NpyArray ya = ReadVerified(dir, files, "targets", io::NpyDtype::kFloat32, 1, sidecar);
  const io::NpyArray aa = ReadVerified(dir, files, "aux", io::NpyDtype::kFloat64, 2, sidecar);
  const io::NpyArray ma = ReadVerified(dir, files, "meta", io::NpyDtype::kInt32, kMetaColumns, sidecar);
  if (ya.rows != xa.rows || aa.rows != xa.rows || ma.rows != xa.rows) {
    throw Error(sidecar + ": the arrays have different row counts (" + std::to_string(xa.rows) + ", " +
                std::to_string(ya.rows) + ", " + std::to_string(aa.rows) + ", " + std::to_string(ma.rows) + ")");
  }
  if (xa.rows == 0) throw Error(sidecar + ": the dataset has no rows");
  d.rows = static_cast<int>(xa.rows);
  d.features = static_cast<int>(f);
  d.x = Values<float>(xa);
  d.y = Values<float>(ya);
  const std::vector<double> aux = Values<double>(aa);
  d.meta = Values<std::int32_t>(ma);
  CheckFinite(d.x, xa.cols, dir / "regret_features.npy");
  CheckFinite(d.y, 1, dir / "regret_targets.npy");
  CheckFinite(aux, 2, dir / "regret_aux.npy");
  d.y64.resize(static_cast<std::size_t>(d.rows));
  for (int r = 0; r < d.rows; ++r) {
    d.y64[static_cast<std::size_t>(r)] = aux[static_cast<std::size_t>(r) * 2];
    if (d.tree(r) < 0 || d.player(r) < 0 || d.infoset(r) < 0 || d.action(r) < 0) {
      throw Error((dir / "regret_meta.npy").string() + ": negative id at row " + std::to_string(r));
    }
  }
  return d;
}

TreeSplit SplitByTree(const RegretData& data, double val_fraction, std::uint64_t seed) {
  std::vector<int> all(static_cast<std::size_t>(data.rows));
  for (int r = 0; r < data.rows; ++r) all[static_cast<std::size_t>(r)] = r;
  return SplitRowsByTree(data, all, val_fraction, DeriveSeed(seed, kSplitStream));
}

TreeSplit SplitRowsByTree(const RegretData& data, std::span<const int> rows, double val_fraction,
                          std::uint64_t rng_seed) {
  std::set<int> ids;
  for (int r : rows) ids.insert(data.tree(r));
  std::vector<int> trees(ids.begin(), ids.end());
  const int n = static_cast<int>(trees.size());
  if (n < 2) {
    throw Error((data.dir / "regret_meta.npy").string() + ": " + std::to_string(n) +
                " tree; a split by tree needs at least 2 (enumerate more pairs)");
  }
  Rng rng(rng_seed);
  for (std::size_t i = trees.size() - 1; i > 0; --i) {
    std::swap(trees[i], trees[static_cast<std::size_t>(rng.UniformInt(i + 1))]);
  }
  const int n_val = std::clamp(static_cast<int>(std::lround(val_fraction * n)), 1, n - 1);
  TreeSplit s;
  s.val_trees.assign(trees.begin(), trees.begin() + n_val);
  s.train_trees.assign(trees.begin() + n_val, trees.end());
  std::sort(s.val_trees.begin(), s.val_trees.end());
  std::sort(s.train_trees.begin(), s.train_trees.end());
  const std::set<int> val(s.val_trees.begin(), s.val_trees.end());
  for (int r : rows) (val.count(data.tree(r)) ? s.val_rows : s.train_rows).push_back(r);
  return s;
}

}  // namespace gtos::regret
