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
  // Rewritten only when it differs: a run resumed with --config RUN_DIR/config.yaml reads the
  // file this would write (main.cc refuses that when the file is not already canonical).
  const fs::path yaml_file = run_dir / "config.yaml";
  if (!fs::is_regular_file(yaml_file, ec) || ReadFileText(yaml_file) != yaml) io::WriteFileAtomic(yaml_file, yaml);
  if (!fs::is_regular_file(hash_file, ec) || ReadFileText(hash_file) != hash + "  config.yaml\n") {
    io::WriteFileAtomic(hash_file, hash + "  config.yaml\n");
  }
}

}  // namespace gtos::coord
