// Command-line checks shared by every GTOS program (gtos, gtos-coordinator, gtos-worker,
// gtos-trainer): header-only over CLI11, which the programs link already.
//
// CLI11's Range compares with `<` and `>`, so NaN passes it, and "inf" passes an open-ended
// bound; FiniteRange and Finite refuse both. Parse turns every CLI11 usage error into the one
// line GTOS prints for any bad input ("<program>: error: <what> (see --help)") and exit code 1;
// --help and --version behave as CLI11 makes them.
#pragma once

#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <string>

#include "common/core/csv.h"
#include "common/core/error.h"

namespace gtos::cli {

inline std::string RangeText(double lo, double hi) {
  auto num = [](double x) {
    if (x == std::numeric_limits<double>::max()) return std::string("max");
    char buf[40];
    std::snprintf(buf, sizeof buf, "%g", x);
    return std::string(buf);
  };
  return "[" + num(lo) + ", " + num(hi) + "]";
}

// A finite number in [lo, hi] (NaN and infinities refused).
inline CLI::Validator FiniteRange(double lo, double hi) {
  return CLI::Validator(
      [lo, hi](std::string& input) -> std::string {
        double x = 0.0;
        if (!ParseDouble(input, &x)) return "'" + OneLine(input) + "' is not a number";
        if (!std::isfinite(x)) return "'" + OneLine(input) + "' is not finite; give a number in " + RangeText(lo, hi);
        if (!(x >= lo && x <= hi)) return OneLine(input) + " is outside " + RangeText(lo, hi);
        return std::string();
      },
      "NUMBER in " + RangeText(lo, hi));
}

// Any finite number.
inline CLI::Validator Finite() {
  return FiniteRange(std::numeric_limits<double>::lowest(), std::numeric_limits<double>::max());
}
// A finite number > 0.
inline CLI::Validator FinitePositive() {
  return FiniteRange(std::numeric_limits<double>::min(), std::numeric_limits<double>::max());
}

// Seconds to wait for a model or racer bundle on the bus: `gtos pull-model --timeout` and
// `gtos race --pull-timeout` (one check for both).
inline constexpr double kPullTimeoutMinS = 0.01, kPullTimeoutMaxS = 86400.0;
inline CLI::Validator PullTimeout() { return FiniteRange(kPullTimeoutMinS, kPullTimeoutMaxS); }

// Parses the command line. Returns the exit code when the program should stop here (0 after
// --help / --version, 1 after a usage error printed as one line), nullopt to go on.
inline std::optional<int> Parse(CLI::App& app, int argc, const char* const* argv, const char* program) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);
    std::fprintf(stderr, "%s: error: %s (see %s --help)\n", program, OneLine(e.what()).c_str(), program);
    return 1;
  }
  return std::nullopt;
}

}  // namespace gtos::cli
