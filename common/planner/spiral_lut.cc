#include "common/planner/spiral_lut.h"

#include <array>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <utility>
#include <unistd.h>

#include "common/core/error.h"
#include "common/io/atomic_file.h"

namespace gtos {
namespace {

constexpr char kMagic[8] = {'G', 'T', 'O', 'S', 'S', 'P', 'L', 'T'};

std::uint64_t Fnv1a(const void* data, std::size_t n) {
  const auto* p = static_cast<const unsigned char*>(data);
  std::uint64_t h = 1469598103934665603ULL;
  for (std::size_t i = 0; i < n; ++i) {
    h ^= p[i];
    h *= 1099511628211ULL;
  }
  return h;
}

double Node(double a, double b, int n, int i) { return n == 1 ? a : a + (b - a) * i / (n - 1); }
int Nearest(double a, double b, int n, double v) {
  if (n == 1) return 0;
  const double t = (v - a) / (b - a) * (n - 1);
  const long i = std::lround(t);
  return i < 0 || i >= n ? -1 : static_cast<int>(i);
}

}  // namespace

SpiralLut SpiralLut::Build(const SpiralLutGrid& g, const SpiralSolveOptions& o) {
  if (g.nx < 1 || g.ny < 1 || g.nt < 1 || g.nk < 1) throw Error("spiral LUT: empty grid");
  SpiralLut lut;
  lut.grid_ = g;
  lut.data_.assign(g.cells() * 3, -1.0f);
  for (int ik = 0; ik < g.nk; ++ik) {
    const double k0 = Node(g.k0, g.k1, g.nk, ik);
    for (int it = 0; it < g.nt; ++it) {
      const double th = Node(g.t0, g.t1, g.nt, it);
      for (int iy = 0; iy < g.ny; ++iy) {
        const double y = Node(g.y0, g.y1, g.ny, iy);
        Spiral warm;
        bool have_warm = false;
        for (int ix = 0; ix < g.nx; ++ix) {
          const Pose2 goal{Node(g.x0, g.x1, g.nx, ix), y, th};
          SpiralSolveResult r;
          if (have_warm) {
            warm.p0 = k0;
            r = SolveSpiral(goal, warm, o);
          }
          if (!have_warm || r.status != SpiralStatus::kOk) r = SolveSpiral(goal, SpiralInitialGuess(goal, k0), o);
          const std::size_t c = lut.Index(ix, iy, it, ik) * 3;
          if (r.status == SpiralStatus::kOk) {
            lut.data_[c] = static_cast<float>(r.spiral.p1);
            lut.data_[c + 1] = static_cast<float>(r.spiral.p2);
            lut.data_[c + 2] = static_cast<float>(r.spiral.s);
            warm = r.spiral;
            have_warm = true;
          } else {
            ++lut.invalid_;
            have_warm = false;
          }
        }
      }
    }
  }
  return lut;
}

std::filesystem::path SpiralLut::DefaultPath() {
  const char* env = std::getenv("GTOS_CACHE_DIR");
  std::filesystem::path dir;
  if (env && *env) {
    dir = env;
  } else if (const char* xdg = std::getenv("XDG_CACHE_HOME"); xdg && *xdg) {
    dir = std::filesystem::path(xdg) / "gtos";
  } else if (const char* home = std::getenv("HOME"); home && *home) {
    dir = std::filesystem::path(home) / ".cache" / "gtos";
  } else {
    dir = std::filesystem::temp_directory_path() / "gtos-cache";
  }
  return dir / FileName();
}

std::string SpiralLut::FileName() { return "spiral_lut_v" + std::to_string(kFormatVersion) + ".bin"; }

void SpiralLut::Save(const std::filesystem::path& path) const {
  std::error_code ec;
  if (!path.parent_path().empty()) std::filesystem::create_directories(path.parent_path(), ec);
  // A temporary name of this process, fsynced and renamed into place (common/io/atomic_file.h):
  // concurrent builders never interleave, and a full disk is named as such.
  io::AtomicFileWriter out(path);
  auto put = [&](const void* p, std::size_t n) { out.Write(std::string_view(static_cast<const char*>(p), n)); };
  const std::uint32_t version = kFormatVersion;
  const std::uint64_t n = data_.size();
  const std::uint64_t invalid = invalid_;
  const std::uint64_t sum = Fnv1a(data_.data(), data_.size() * sizeof(float));
  put(kMagic, 8);
  put(&version, sizeof(version));
  put(&grid_, sizeof(grid_));
  put(&n, sizeof(n));
  put(&invalid, sizeof(invalid));
  put(&sum, sizeof(sum));
  put(data_.data(), n * sizeof(float));
  out.Commit();
}

std::optional<SpiralLut> SpiralLut::Load(const std::filesystem::path& path, const SpiralLutGrid& grid, std::string* why) {
  std::string reason;
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    reason = "missing";
  } else {
    char magic[8];
    std::uint32_t version = 0;
    SpiralLutGrid g;
    std::uint64_t n = 0, invalid = 0, sum = 0;
    in.read(magic, 8);
    in.read(reinterpret_cast<char*>(&version), sizeof(version));
    in.read(reinterpret_cast<char*>(&g), sizeof(g));
    in.read(reinterpret_cast<char*>(&n), sizeof(n));
    in.read(reinterpret_cast<char*>(&invalid), sizeof(invalid));
    in.read(reinterpret_cast<char*>(&sum), sizeof(sum));
    if (!in || std::memcmp(magic, kMagic, 8) != 0) {
      reason = "not a spiral table";
    } else if (version != kFormatVersion) {
      reason = "format version " + std::to_string(version);
    } else if (!(g == grid) || n != grid.cells() * 3) {
      reason = "different grid";
    } else {
      SpiralLut lut;
      lut.grid_ = g;
      lut.data_.resize(n);
      lut.invalid_ = invalid;
      in.read(reinterpret_cast<char*>(lut.data_.data()), static_cast<std::streamsize>(n * sizeof(float)));
      if (!in) {
        reason = "truncated";
      } else if (Fnv1a(lut.data_.data(), n * sizeof(float)) != sum) {
        reason = "checksum mismatch";
      } else {
        if (why) why->clear();
        return lut;
      }
    }
  }
  if (why) *why = reason;
  return std::nullopt;
}

SpiralLut SpiralLut::LoadOrBuild(const std::filesystem::path& path, const SpiralLutGrid& grid,
                                 bool* rebuilt, std::string* why) {
  std::string reason;
  if (std::optional<SpiralLut> lut = Load(path, grid, &reason)) {
    if (rebuilt) *rebuilt = false;
    if (why) why->clear();
    return std::move(*lut);
  }
  SpiralLut lut = Build(grid);
  lut.Save(path);
  if (rebuilt) *rebuilt = true;
  if (why) *why = reason;
  return lut;
}

bool SpiralLut::Lookup(const Pose2& goal, double kappa0, Spiral* out) const {
  const SpiralLutGrid& g = grid_;
  const int ix = Nearest(g.x0, g.x1, g.nx, goal.x), iy = Nearest(g.y0, g.y1, g.ny, goal.y);
  const int it = Nearest(g.t0, g.t1, g.nt, goal.theta), ik = Nearest(g.k0, g.k1, g.nk, kappa0);
  if (ix < 0 || iy < 0 || it < 0 || ik < 0) return false;
  const std::size_t c = Index(ix, iy, it, ik) * 3;
  if (data_[c + 2] < 0.0f) return false;
  out->p0 = kappa0;
  out->p1 = data_[c];
  out->p2 = data_[c + 1];
  out->p3 = 0.0;
  out->s = data_[c + 2];
  return true;
}

SpiralSolveResult SpiralLut::Solve(const Pose2& goal, double kappa0, const SpiralSolveOptions& o) const {
  Spiral init;
  if (Lookup(goal, kappa0, &init)) {
    SpiralSolveResult r = SolveSpiral(goal, init, o);
    if (r.status == SpiralStatus::kOk) return r;
  }
  return SolveSpiral(goal, SpiralInitialGuess(goal, kappa0), o);
}

void SpiralLut::SolveAll(std::span<const Pose2> goals, double kappa0, std::span<SpiralSolveResult> out,
                         const SpiralSolveOptions& o) const {
  const int n = static_cast<int>(goals.size());
  GTOS_CHECK(n <= kMaxSpiralBatch && out.size() == goals.size(), "SolveAll: at most kMaxSpiralBatch goals");
  Pose2 g[kMaxSpiralBatch];
  Spiral init[kMaxSpiralBatch];
  SpiralSolveResult r[kMaxSpiralBatch];
  int lane[kMaxSpiralBatch];
  // From the table's seeds where it has one.
  int m = 0;
  for (int i = 0; i < n; ++i) {
    if (Lookup(goals[i], kappa0, &init[m])) {
      g[m] = goals[i];
      lane[m++] = i;
    }
  }
  SolveSpirals(std::span<const Pose2>(g, m), std::span<const Spiral>(init, m), std::span<SpiralSolveResult>(r, m), o);
  std::array<bool, kMaxSpiralBatch> done{};
  for (int u = 0; u < m; ++u) {
    if (r[u].status == SpiralStatus::kOk) {
      out[lane[u]] = r[u];
      done[lane[u]] = true;
    }
  }
  // The cold initial guess for the rest.
  m = 0;
  for (int i = 0; i < n; ++i) {
    if (done[i]) continue;
    g[m] = goals[i];
    init[m] = SpiralInitialGuess(goals[i], kappa0);
    lane[m++] = i;
  }
  SolveSpirals(std::span<const Pose2>(g, m), std::span<const Spiral>(init, m), std::span<SpiralSolveResult>(r, m), o);
  for (int u = 0; u < m; ++u) out[lane[u]] = r[u];
}

}  // namespace gtos
