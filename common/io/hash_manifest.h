// The SHA-256s a run directory records for the files it writes and later reads back, so that a
// file changed, truncated or copied in from elsewhere is refused before it is used.
//
// RUN_DIR/hashes.sha256 holds "<sha256>  <relative path>" lines (the format of sha256sum, so
// `cd RUN_DIR && sha256sum -c hashes.sha256` checks it by hand), rewritten atomically after each
// recorded write. config.yaml keeps its own config.sha256 (coordinator/run_dir.h);
// synthesize/state.json carries its hash inside (coordinator/synthesize.cc), the dataset its
// sidecar (common/game/dataset.h) and the model file its own checksum.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

namespace gtos::io {

inline constexpr const char* kHashManifest = "hashes.sha256";

// Hashes dir/rel and records it in dir/hashes.sha256 (replacing an older line for rel).
void RecordFileHash(const std::filesystem::path& dir, std::string_view rel);

// Throws gtos::Error naming dir/rel when the file is missing, when the manifest records no hash
// for it, or when its hash differs from the recorded one. `fix` says what to do ("rerun
// --stages synthesize") and ends the message.
void VerifyFileHash(const std::filesystem::path& dir, std::string_view rel, std::string_view fix);

// Throws gtos::Error unless the first field of sha_file (a "<sha256>  <name>" line) is the
// SHA-256 of `file` (config.yaml against config.sha256).
void VerifyAgainstSha256File(const std::filesystem::path& file, const std::filesystem::path& sha_file,
                             std::string_view fix);

}  // namespace gtos::io
