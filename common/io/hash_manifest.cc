#include "common/io/hash_manifest.h"

#include <map>
#include <sstream>

#include "common/core/error.h"
#include "common/core/file.h"
#include "common/io/atomic_file.h"
#include "common/io/safe_path.h"
#include "common/io/sha256.h"

namespace gtos::io {
namespace fs = std::filesystem;
namespace {

// rel -> hash; a malformed manifest is an error naming it.
std::map<std::string, std::string> ReadManifest(const fs::path& file) {
  std::map<std::string, std::string> out;
  std::error_code ec;
  if (!fs::exists(fs::symlink_status(file, ec))) return out;
  const std::string text = ReadRegularFile(file, "hash manifest", std::size_t{1} << 20);
  std::istringstream in(text);
  std::string line;
  int no = 0;
  while (std::getline(in, line)) {
    ++no;
    if (line.empty()) continue;
    const std::string hash = line.substr(0, 64);
    if (line.size() < 67 || !IsSha256Hex(hash) || line.compare(64, 2, "  ") != 0 ||
        !WhyNotConfined(line.substr(66)).empty()) {
      throw Error(file.string() + ":" + std::to_string(no) +
                  ": not a '<sha256>  <file>' line (the manifest is damaged; rerun the stage that wrote the file)");
    }
    out[line.substr(66)] = hash;
  }
  return out;
}

}  // namespace

void RecordFileHash(const fs::path& dir, std::string_view rel) {
  const std::string why = WhyNotConfined(rel);
  GTOS_CHECK(why.empty(), "recorded names are the program's own");
  const fs::path manifest = dir / kHashManifest;
  std::map<std::string, std::string> m = ReadManifest(manifest);
  m[std::string(rel)] = Sha256File(dir / rel);
  std::string text;
  for (const auto& [name, hash] : m) text += hash + "  " + name + "\n";
  WriteFileAtomic(manifest, text);
}

void VerifyFileHash(const fs::path& dir, std::string_view rel, std::string_view fix) {
  const fs::path file = dir / rel;
  RequireRegularFile(file, "");
  const fs::path manifest = dir / kHashManifest;
  const std::map<std::string, std::string> m = ReadManifest(manifest);
  const auto it = m.find(std::string(rel));
  if (it == m.end()) {
    throw Error(file.string() + ": no SHA-256 recorded for it in " + manifest.string() +
                " (this run did not write it); " + std::string(fix));
  }
  const std::string now = Sha256File(file);
  if (now != it->second) {
    throw Error(file.string() + ": SHA-256 " + now.substr(0, 12) + "... differs from the " + it->second.substr(0, 12) +
                "... the run recorded in " + manifest.string() + " (the file was changed after it was written); " +
                std::string(fix));
  }
}

void VerifyAgainstSha256File(const fs::path& file, const fs::path& sha_file, std::string_view fix) {
  RequireRegularFile(file, "");
  const std::string text = ReadRegularFile(sha_file, "hash file", 4096);
  const std::string recorded = text.substr(0, text.find_first_of(" \n"));
  if (!IsSha256Hex(recorded)) throw Error(sha_file.string() + ": not a '<sha256>  <file>' line; " + std::string(fix));
  const std::string now = Sha256File(file);
  if (now != recorded) {
    throw Error(file.string() + ": SHA-256 " + now.substr(0, 12) + "... differs from the " + recorded.substr(0, 12) +
                "... recorded in " + sha_file.string() + " (the file was changed after the run wrote it); " +
                std::string(fix));
  }
}

}  // namespace gtos::io
