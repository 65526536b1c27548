// Names that arrive from outside (the bus, a bundle, a run directory's files) and become paths.
//
// A name is confined when joined under any folder it cannot leave it: it is relative, made of
// '/'-separated components that are neither empty, "." nor "..", and holds only printable ASCII
// other than '\' (no NUL, no control characters, no backslash that another tool could read as a
// separator). Limits: 255 bytes a component, 1024 in all. A symlink already inside the folder
// is not this check's business: the folders these names are joined under are the program's own.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

namespace gtos::io {

// The reason `name` is not a confined relative name, or "" when it is.
std::string WhyNotConfined(std::string_view name);

// root / name, or gtos::Error("<what>: name '<name>' <reason> (names must be relative paths
// inside the folder, without '..')") when the name is not confined.
std::filesystem::path ConfinedPath(const std::filesystem::path& root, std::string_view name, std::string_view what);

// `s` for a message: printable ASCII as it is, other bytes as \xHH, cut after 200 bytes.
std::string PrintableName(std::string_view s);

// True when `hex` is a SHA-256 digest in lowercase hex (64 characters of 0-9a-f): the only form
// content ids take, so one can be used as a file name.
bool IsSha256Hex(std::string_view hex);

}  // namespace gtos::io
