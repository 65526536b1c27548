// The one way GTOS reads a file that somebody handed it (a config, an agent, a map, a CSV, a
// model, a dataset, a run directory's files, an asset): regular files only, bounded in size,
// never blocking. A FIFO, socket or device given where a file is expected is refused without
// opening it for a blocking read (it is opened O_NONBLOCK and checked with fstat on the open
// descriptor, so a path swapped between the check and the open is caught too); a directory is
// refused with a one-line gtos::Error that names the file and says what to pass instead.
#pragma once

#include <cstddef>
#include <cstdio>
#include <filesystem>
#include <string>
#include <string_view>

namespace gtos {

// Default cap of ReadRegularFile: 1 GiB. Readers of small text files pass less.
inline constexpr std::size_t kMaxInputFileBytes = std::size_t{1} << 30;
// Cap for configuration-like text (YAML, JSON sidecars, CSV tables): 64 MiB.
inline constexpr std::size_t kMaxTextFileBytes = std::size_t{64} << 20;

// Why `path` is not a readable regular file, or "" when it is one: "not found", "is a directory
// (pass a file)", "is a FIFO, not a regular file", ... `what` names the file's role in the
// message ("agent file", "map image").
std::string WhyNotRegularFile(const std::filesystem::path& path);

// Throws gtos::Error("<path>: <what> <reason>") unless `path` is an existing regular file
// (symlinks to one are fine).
void RequireRegularFile(const std::filesystem::path& path, std::string_view what);

// The whole file. Throws gtos::Error naming the file when it is missing, not a regular file,
// unreadable, or larger than max_bytes (the message says the limit).
std::string ReadRegularFile(const std::filesystem::path& path, std::string_view what,
                            std::size_t max_bytes = kMaxInputFileBytes);

// An open, read-only descriptor on a regular file (O_NONBLOCK cleared after the fstat check), or
// gtos::Error as above. The caller closes it. *size gets the file's size when non-null.
int OpenRegularFile(const std::filesystem::path& path, std::string_view what, std::size_t* size = nullptr);

// True when a and b name the same existing file (same device and inode), or are the same path
// after normalisation when neither exists. Used to refuse an output written onto an input.
bool SameFile(const std::filesystem::path& a, const std::filesystem::path& b);

// Throws gtos::Error("<output>: <option> would overwrite the input <input> ...") when SameFile.
void RefuseOutputOntoInput(const std::filesystem::path& output, std::string_view option,
                           const std::filesystem::path& input);

}  // namespace gtos
