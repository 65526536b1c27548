#include "coordinator/run_dir.h"

#include "common/core/csv.h"
#include "common/core/error.h"
#include "common/io/atomic_file.h"
#include "common/io/sha256.h"

namespace gtos::coord {
namespace fs = std::filesystem;

void PrepareRunDir(const config::RunConfig& config, const fs::path& run_dir) {
  config.Validate();
  std::error_code ec;
  fs::create_directories(run_dir, ec);
  if (ec || !fs::is_directory(run_dir)) {
    throw Error(run_dir.string() + ": cannot create the run directory (" + ec.message() + ")");
  }
  const std::string yaml = config::ToYaml(config);
  const std::string hash = config::ConfigHash(config);
  const fs::path hash_file = run_dir / "config.sha256";
  if (fs::exists(hash_file)) {
    std::string old = ReadFileText(hash_file);
    old = old.substr(0, old.find_first_of(" \n"));
    if (old != hash) {
      throw Error(run_dir.string() + ": the run directory holds another config (sha256 " + old.substr(0, 12) +
                  "..., this one " + hash.substr(0, 12) + "...); use a new --run-dir or the same config");
    }
  }
  io::WriteFileAtomic(run_dir / "config.yaml", yaml);
  io::WriteFileAtomic(hash_file, hash + "  config.yaml\n");
}

std::string DefaultRunId(const config::RunConfig& config, const fs::path& run_dir) {
  std::string abs = fs::absolute(run_dir).lexically_normal().string();
  while (abs.size() > 1 && abs.back() == '/') abs.pop_back();  // "runs/q/" and "runs/q" are one run
  return io::Sha256Hex(config::ConfigHash(config) + "\n" + abs).substr(0, 16);
}

}  // namespace gtos::coord
