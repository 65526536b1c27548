// A lookup table of cubic spirals over (dx, dy, dtheta, kappa0) in the car frame, built by the
// project itself with SolveSpiral and cached on disk (versioned, checksummed, rebuilt when missing
// or stale). At run time the nearest cell seeds Newton's method, so a lookup costs one or two
// iterations instead of a cold solve.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "common/planner/spiral.h"

namespace gtos {

struct SpiralLutGrid {
  double x0 = 0.2, x1 = 4.6;      int nx = 45;   // dx (m), 0.1 m steps
  double y0 = -3.2, y1 = 3.2;     int ny = 65;   // dy (m), 0.1 m steps
  double t0 = -1.5707963267948966, t1 = 1.5707963267948966; int nt = 17;  // dtheta (rad), pi/16
  double k0 = -1.2, k1 = 1.2;     int nk = 9;    // kappa0 (1/m), 0.3 steps
  std::size_t cells() const { return static_cast<std::size_t>(nx) * ny * nt * nk; }
  bool operator==(const SpiralLutGrid&) const = default;
};

class SpiralLut {
 public:
  static constexpr std::uint32_t kFormatVersion = 2;  // 2: spirals integrated with SinCosBatch

  // Builds the table (cells that do not converge or break the solver's limits are marked
  // invalid and counted).
  static SpiralLut Build(const SpiralLutGrid& grid, const SpiralSolveOptions& options = {});
  // Loads `path` when it holds a table of this version, grid and a valid checksum; otherwise
  // builds one and writes it atomically. `rebuilt` tells which happened.
  static SpiralLut LoadOrBuild(const std::filesystem::path& path, const SpiralLutGrid& grid,
                               bool* rebuilt = nullptr, std::string* why = nullptr);
  // `path` when it holds a table of this version and grid with a valid checksum, else nullopt
  // (`why`: missing, not a spiral table, format version N, different grid, truncated, checksum
  // mismatch). Never writes.
  static std::optional<SpiralLut> Load(const std::filesystem::path& path, const SpiralLutGrid& grid,
                                       std::string* why = nullptr);
  // Default cache file: $GTOS_CACHE_DIR, else $XDG_CACHE_HOME/gtos, else ~/.cache/gtos.
  static std::filesystem::path DefaultPath();
  // The table's file name for this format version (spiral_lut_v<kFormatVersion>.bin): in the
  // cache folder, and in the installed data folder, where the install ships a prebuilt table.
  static std::string FileName();

  void Save(const std::filesystem::path& path) const;

  const SpiralLutGrid& grid() const { return grid_; }
  std::size_t invalid_cells() const { return invalid_; }
  // Nearest cell's spiral (p0 set to kappa0 of the query); false when outside the grid or the
  // cell is invalid.
  bool Lookup(const Pose2& goal, double kappa0, Spiral* out) const;
  // Lookup + Newton refinement; falls back to the cold initial guess when the cell is invalid.
  SpiralSolveResult Solve(const Pose2& goal, double kappa0, const SpiralSolveOptions& o = {}) const;
  // Solve of up to kMaxSpiralBatch goals with the same kappa0, bit for bit (one SolveSpirals batch
  // from the table's seeds, one from the cold guesses for the goals that need them).
  void SolveAll(std::span<const Pose2> goals, double kappa0, std::span<SpiralSolveResult> out,
                const SpiralSolveOptions& o = {}) const;

 private:
  std::size_t Index(int ix, int iy, int it, int ik) const {
    return ((static_cast<std::size_t>(ik) * grid_.nt + it) * grid_.ny + iy) * grid_.nx + ix;
  }
  SpiralLutGrid grid_;
  std::vector<float> data_;  // per cell: p1, p2, s (s < 0: invalid)
  std::size_t invalid_ = 0;
};

}  // namespace gtos
