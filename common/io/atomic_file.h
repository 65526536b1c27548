// Crash-safe file writes: the content goes to a temporary file in the target's directory, is
// fsync'ed, renamed over the target (rename(2) is atomic within one file system) and the
// directory is fsync'ed. A reader therefore sees either the old file or the complete new one,
// never a half-written file, even after a crash or power loss. A writer destroyed without
// Commit() (an exception, an early return) removes its temporary file and leaves the target as
// it was.
#pragma once

#include <cstddef>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>

#include <nlohmann/json_fwd.hpp>

namespace gtos::io {

class AtomicFileWriter {
 public:
  // Creates "<target>.tmp.<pid>.<n>" next to the target. Throws gtos::Error naming the file if
  // the directory does not exist or is not writable.
  explicit AtomicFileWriter(std::filesystem::path target);
  ~AtomicFileWriter();
  AtomicFileWriter(const AtomicFileWriter&) = delete;
  AtomicFileWriter& operator=(const AtomicFileWriter&) = delete;

  void Write(std::span<const std::byte> bytes);
  void Write(std::string_view text);
  // fsync, rename over the target, fsync the directory. Throws gtos::Error on an I/O failure
  // (the target is then unchanged). At most once.
  void Commit();

  const std::filesystem::path& target() const { return target_; }
  const std::filesystem::path& temp_path() const { return temp_; }

 private:
  std::filesystem::path target_;
  std::filesystem::path temp_;
  int fd_ = -1;
  bool committed_ = false;
};

// One-shot helpers.
void WriteFileAtomic(const std::filesystem::path& target, std::string_view bytes);
// Pretty-printed (2-space indent) JSON with a trailing newline.
void WriteJsonAtomic(const std::filesystem::path& target, const nlohmann::json& value);

}  // namespace gtos::io
