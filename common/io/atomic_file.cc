#include "common/io/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <nlohmann/json.hpp>

#include "common/core/error.h"

namespace gtos::io {
namespace {

std::atomic<unsigned long> g_temp_counter{0};

std::string Errno() { return std::strerror(errno); }

// A write error in words and what to do: a full disk (or quota) is named as such, with the file.
std::string WriteError(const std::string& file, const char* what, const char* otherwise) {
  if (errno == ENOSPC || errno == EDQUOT) {
    return file + ": no space left on device (" + what + " failed; free space on that file system or write elsewhere)";
  }
  return file + ": " + what + " failed: " + Errno() + "; " + otherwise;
}

void FsyncDirectory(const std::filesystem::path& dir) {
  const int dfd = ::open(dir.empty() ? "." : dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd < 0) throw Error(dir.string() + ": cannot open directory to fsync: " + Errno());
  const int rc = ::fsync(dfd);
  const int saved = errno;
  ::close(dfd);
  if (rc != 0) {
    errno = saved;
    throw Error(dir.string() + ": fsync of the directory failed: " + Errno());
  }
}

}  // namespace

AtomicFileWriter::AtomicFileWriter(std::filesystem::path target) : target_(std::move(target)) {
  if (target_.filename().empty()) {
    throw Error("atomic write: target '" + target_.string() + "' has no file name; pass a file path");
  }
  temp_ = target_;
  temp_ += ".tmp." + std::to_string(::getpid()) + "." + std::to_string(g_temp_counter.fetch_add(1));
  fd_ = ::open(temp_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd_ < 0) {
    if (errno == ENOSPC || errno == EDQUOT) throw Error(WriteError(target_.string(), "creating a temporary file", ""));
    throw Error(target_.string() + ": cannot create temporary file " + temp_.string() + ": " + Errno() +
                "; check that the directory exists and is writable");
  }
}

AtomicFileWriter::~AtomicFileWriter() {
  if (fd_ >= 0) ::close(fd_);
  if (!committed_) ::unlink(temp_.c_str());
}

void AtomicFileWriter::Write(std::span<const std::byte> bytes) {
  GTOS_CHECK(!committed_ && fd_ >= 0, "AtomicFileWriter::Write after Commit");
  const char* p = reinterpret_cast<const char*>(bytes.data());
  std::size_t left = bytes.size();
  while (left > 0) {
    const ssize_t n = ::write(fd_, p, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw Error(WriteError(target_.string(), "writing", "check the disk"));
    }
    p += n;
    left -= static_cast<std::size_t>(n);
  }
}

void AtomicFileWriter::Write(std::string_view text) { Write(std::as_bytes(std::span(text.data(), text.size()))); }

void AtomicFileWriter::Commit() {
  GTOS_CHECK(!committed_ && fd_ >= 0, "AtomicFileWriter::Commit called twice");
  if (::fsync(fd_) != 0) throw Error(WriteError(target_.string(), "fsync", "check the disk"));
  const int rc = ::close(fd_);
  fd_ = -1;
  if (rc != 0) throw Error(WriteError(target_.string(), "close", "check the disk"));
  if (std::rename(temp_.c_str(), target_.c_str()) != 0) {
    throw Error(target_.string() + ": rename from " + temp_.string() + " failed: " + Errno() +
                "; check that the target is not a directory and the file system is writable");
  }
  committed_ = true;
  FsyncDirectory(target_.parent_path());
}

void WriteFileAtomic(const std::filesystem::path& target, std::string_view bytes) {
  AtomicFileWriter w(target);
  w.Write(bytes);
  w.Commit();
}

void WriteJsonAtomic(const std::filesystem::path& target, const nlohmann::json& value) {
  WriteFileAtomic(target, value.dump(2) + "\n");
}

}  // namespace gtos::io
