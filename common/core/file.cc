#include "common/core/file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "common/core/error.h"

namespace gtos {
namespace fs = std::filesystem;
namespace {

std::string KindOf(mode_t m) {
  if (S_ISDIR(m)) return "is a directory (pass a file)";
  if (S_ISFIFO(m)) return "is a FIFO, not a regular file (pass a regular file)";
  if (S_ISSOCK(m)) return "is a socket, not a regular file (pass a regular file)";
  if (S_ISCHR(m) || S_ISBLK(m)) return "is a device, not a regular file (pass a regular file)";
  if (!S_ISREG(m)) return "is not a regular file (pass a regular file)";
  return "";
}

std::string Where(const fs::path& path, std::string_view what) {
  return path.string() + ": " + (what.empty() ? std::string() : std::string(what) + " ");
}

// "1.0 MiB", "64.0 KiB", "100 bytes".
std::string Human(std::size_t bytes) {
  char buf[48];
  const double b = static_cast<double>(bytes);
  if (bytes >= (std::size_t{1} << 30)) {
    std::snprintf(buf, sizeof buf, "%.1f GiB", b / 1073741824.0);
  } else if (bytes >= (std::size_t{1} << 20)) {
    std::snprintf(buf, sizeof buf, "%.1f MiB", b / 1048576.0);
  } else if (bytes >= 1024) {
    std::snprintf(buf, sizeof buf, "%.1f KiB", b / 1024.0);
  } else {
    std::snprintf(buf, sizeof buf, "%zu bytes", bytes);
  }
  return buf;
}

}  // namespace

std::string WhyNotRegularFile(const fs::path& path) {
  if (path.empty()) return "is an empty path (pass a file)";
  struct stat st{};
  if (::stat(path.c_str(), &st) != 0) {
    if (errno == ENOENT || errno == ENOTDIR) return "not found (check the path)";
    return std::string("cannot be examined: ") + std::strerror(errno);
  }
  return KindOf(st.st_mode);
}

void RequireRegularFile(const fs::path& path, std::string_view what) {
  const std::string why = WhyNotRegularFile(path);
  if (!why.empty()) throw Error(Where(path, what) + why);
}

int OpenRegularFile(const fs::path& path, std::string_view what, std::size_t* size) {
  RequireRegularFile(path, what);
  // O_NONBLOCK: should the path have become a FIFO since the stat, open() does not wait for a
  // writer; fstat on the descriptor then says what it really is.
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK | O_NOCTTY);
  if (fd < 0) {
    throw Error(Where(path, what) + "cannot be opened for reading: " + std::strerror(errno) + " (check permissions)");
  }
  struct stat st{};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    const std::string why = ::fstat(fd, &st) != 0 ? std::string("cannot be examined") : KindOf(st.st_mode);
    ::close(fd);
    throw Error(Where(path, what) + why);
  }
  const int flags = ::fcntl(fd, F_GETFL);
  if (flags >= 0) ::fcntl(fd, F_SETFL, flags & ~O_NONBLOCK);
  if (size) *size = static_cast<std::size_t>(st.st_size);
  return fd;
}

std::string ReadRegularFile(const fs::path& path, std::string_view what, std::size_t max_bytes) {
  std::size_t size = 0;
  const int fd = OpenRegularFile(path, what, &size);
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  if (size > max_bytes) {
    throw Error(Where(path, what) + "is " + std::to_string(size) + " bytes, more than the " + Human(max_bytes) +
                " this reader accepts (is it the right file?)");
  }
  std::string out;
  out.resize(size);
  std::size_t got = 0;
  for (;;) {
    if (got == out.size()) {
      // The file may have grown since the fstat: read on, within the cap.
      if (out.size() >= max_bytes) {
        char probe;
        const ssize_t n = ::read(fd, &probe, 1);
        if (n > 0) throw Error(Where(path, what) + "grew past the " + Human(max_bytes) + " this reader accepts");
        break;
      }
      out.resize(std::min(max_bytes, std::max<std::size_t>(out.size() * 2, 4096)));
    }
    const ssize_t n = ::read(fd, out.data() + got, out.size() - got);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw Error(Where(path, what) + "read failed: " + std::strerror(errno));
    }
    if (n == 0) break;
    got += static_cast<std::size_t>(n);
  }
  out.resize(got);
  return out;
}

bool SameFile(const fs::path& a, const fs::path& b) {
  if (a.empty() || b.empty()) return false;
  struct stat sa{}, sb{};
  const bool ea = ::stat(a.c_str(), &sa) == 0, eb = ::stat(b.c_str(), &sb) == 0;
  if (ea && eb) return sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
  if (ea != eb) return false;
  std::error_code ec;
  const fs::path na = fs::weakly_canonical(a, ec);
  const fs::path nb = fs::weakly_canonical(b, ec);
  return !ec && na == nb;
}

void RefuseOutputOntoInput(const fs::path& output, std::string_view option, const fs::path& input) {
  if (SameFile(output, input)) {
    throw Error(output.string() + ": " + std::string(option) + " would overwrite the input " + input.string() +
                " (write the output to another path)");
  }
}

}  // namespace gtos
