// Error channels (docs/layout.md#the-rules):
//  - gtos::Error: bad input (file, config, message). Its what() is one line that names the
//    file or field, what is wrong and how to fix it. Caught at a program's top level, printed,
//    non-zero exit.
//  - GTOS_CHECK: a broken invariant, i.e. a bug. Throws gtos::InternalError with file:line.
#pragma once

#include <stdexcept>
#include <string>
#include <string_view>

namespace gtos {

class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& what) : std::runtime_error(what) {}
};

class InternalError : public std::logic_error {
 public:
  explicit InternalError(const std::string& what) : std::logic_error(what) {}
};

// `what` as the one line a program prints: line breaks and other control characters become
// escapes (\n, \x1B), so an error quoting a hostile value (a file name, a YAML scalar) stays one
// line. The programs' top-level handlers print every error through it.
std::string OneLine(std::string_view what);

[[noreturn]] void ThrowCheckFailure(const char* expr, const char* file, int line,
                                    const std::string& detail);

}  // namespace gtos

#define GTOS_CHECK(cond, detail)                                              \
  do {                                                                        \
    if (!(cond)) ::gtos::ThrowCheckFailure(#cond, __FILE__, __LINE__, detail); \
  } while (false)
