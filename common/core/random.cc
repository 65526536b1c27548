#include "common/core/random.h"

#include <cmath>

namespace gtos {
namespace {

// Standard normal CDF.
double Phi(double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); }

// Inverse by bisection: slow but exact to double precision, run once for the table.
double InversePhi(double p) {
  double lo = -40.0, hi = 40.0;
  for (int it = 0; it < 200 && hi - lo > 1e-15; ++it) {
    const double mid = 0.5 * (lo + hi);
    (Phi(mid) < p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

struct NormalTableData {
  float t[4097];
  NormalTableData() {
    constexpr double kPmin = 0x1.0p-20;
    for (int k = 0; k <= 4096; ++k) {
      double p = k / 4096.0;
      if (p < kPmin) p = kPmin;
      if (p > 1.0 - kPmin) p = 1.0 - kPmin;
      t[k] = static_cast<float>(InversePhi(p));
    }
  }
};

}  // namespace

const float* Rng::NormalTable() {
  static const NormalTableData table;  // thread-safe initialisation
  return table.t;
}

std::uint64_t Rng::UniformInt(std::uint64_t n) {
  __extension__ typedef unsigned __int128 u128;
  u128 m = static_cast<u128>(NextU64()) * n;
  auto low = static_cast<std::uint64_t>(m);
  if (low < n) {
    const std::uint64_t threshold = (0 - n) % n;
    while (low < threshold) {
      m = static_cast<u128>(NextU64()) * n;
      low = static_cast<std::uint64_t>(m);
    }
  }
  return static_cast<std::uint64_t>(m >> 64);
}

double Rng::Normal() {
  while (true) {
    const double u = 2.0 * Uniform() - 1.0;
    const double v = 2.0 * Uniform() - 1.0;
    const double s = u * u + v * v;
    if (s > 0.0 && s < 1.0) return u * std::sqrt(-2.0 * std::log(s) / s);
  }
}

}  // namespace gtos
