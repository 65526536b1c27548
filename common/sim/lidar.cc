#include "common/sim/lidar.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <string>

#if defined(__AVX512F__)
#include <immintrin.h>
#endif

#include "common/core/angles.h"
#include "common/core/error.h"

namespace gtos {

void LidarConfig::Validate() const {
  if (beams < 2 || beams > 100000) throw Error("lidar: 'beams' must be in [2, 100000]");
  if (!(fov > 0.0 && fov <= kTwoPi)) throw Error("lidar: 'fov' must be in (0, 2pi]");
  if (!(max_range > 0.0)) throw Error("lidar: 'max_range' must be > 0");
  if (!(noise_std >= 0.0)) throw Error("lidar: 'noise_std' must be >= 0");
}

Lidar::Lidar(const LidarConfig& config) : config_(config) {
  config_.Validate();
  const int n = config_.beams;
  angles_.resize(n);
  cos_.resize(n);
  sin_.resize(n);
  cosd_.resize(n);
  sind_.resize(n);
  const double inc = config_.fov / (n - 1);
  for (int i = 0; i < n; ++i) {
    angles_[i] = -config_.fov / 2.0 + i * inc;
    cosd_[i] = std::cos(angles_[i]);
    sind_[i] = std::sin(angles_[i]);
    cos_[i] = static_cast<float>(cosd_[i]);
    sin_[i] = static_cast<float>(sind_[i]);
  }
  // The angles increase over at most 2 pi around 0: the beams with cos > 0 are contiguous.
  forward_begin_ = n;
  forward_end_ = n;
  for (int i = 0; i < n; ++i) {
    if (cosd_[i] > 0.0) {
      forward_begin_ = std::min(forward_begin_, i);
      forward_end_ = i + 1;
    }
  }
  if (forward_begin_ == n) forward_end_ = n;
  for (int i = forward_begin_; i < forward_end_; ++i) ttc_order_.push_back(i);
  auto key = [&](int i) { return std::fabs(std::fabs(angles_[i]) - kPi / 4.0); };
  std::stable_sort(ttc_order_.begin(), ttc_order_.end(), [&](int a, int b) { return key(a) < key(b); });
  ttc_slot_.assign(n, 0);
  for (std::size_t j = 0; j < ttc_order_.size(); ++j) {
    const int b = ttc_order_[j];
    ttc_cos_.push_back(cos_[b]);
    ttc_sin_.push_back(sin_[b]);
    ttc_slot_[b] = static_cast<std::int32_t>(j);
  }
  // Every noise term is sigma * (t[j] + frac (t[j+1] - t[j])) >= sigma * (min t - margin).
  const float* table = Rng::NormalTable();
  const float zmin = *std::min_element(table, table + 4097);
  noise_min_ = config_.noise_std == 0.0 ? 0.0f : static_cast<float>(config_.noise_std) * (zmin - 1e-3f);
}

namespace {

// What every scan kernel needs: the pose in grid cells, the beam fan, the map's arrays.
struct ScanSetup {
  float c, s;    // rotation of the fan into the grid frame
  float ox, oy;  // origin in grid cells
  float wf, hf;  // map size in cells
  int width, sentinel;
  const float* edt;
  float max_cells, res, max_range;
};

ScanSetup MakeScanSetup(const OccupancyMap& map, double x, double y, double yaw, double max_range) {
  ScanSetup k;
  double gx0, gy0;
  map.WorldToGrid(x, y, &gx0, &gy0);
  const double rel = yaw - map.origin_yaw();
  k.c = static_cast<float>(std::cos(rel));
  k.s = static_cast<float>(std::sin(rel));
  k.ox = static_cast<float>(gx0);
  k.oy = static_cast<float>(gy0);
  k.wf = static_cast<float>(map.width());
  k.hf = static_cast<float>(map.height());
  k.width = map.width();
  k.sentinel = static_cast<int>(map.sentinel_index());
  k.edt = map.edt_cells();
  k.max_cells = static_cast<float>(max_range * map.inv_resolution());
  k.res = static_cast<float>(map.resolution());
  k.max_range = static_cast<float>(max_range);
  return k;
}

#if defined(__AVX512F__)
// GCC 12's AVX-512 headers start some intrinsics from _mm512_undefined_*() and then warn that it
// "may be used uninitialized" (a false positive in the headers, not in this code).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
// Two interleaved groups of 16 consecutive beams (independent gathers in flight); a group runs
// until all its lanes are done, then stores its 16 ranges and takes the next 16 beams (no
// per-lane refill: expand-loads and scatters cost more than the idle lanes). Per lane exactly the
// portable kernel's operations: direction c cos - s sin, s cos + c sin; then repeatedly
// d = edt[cell], t = tot + d, p += d * dir; done when d == 0 or t > max_cells; range
// min(t * res, max_range). (Plain locals, not arrays, so that the state stays in registers.)
struct ScanGroup {
  __m512 px, py, dx, dy, tot;
  __mmask16 act, lanes;
  int base;
};

struct ScanConsts {
  __m512 vc, vs, vox, voy, vwf, vhf, vzero, vmaxc, vres, vmaxr;
  __m512i vwidth, vsent;
  explicit ScanConsts(const ScanSetup& k)
      : vc(_mm512_set1_ps(k.c)), vs(_mm512_set1_ps(k.s)), vox(_mm512_set1_ps(k.ox)), voy(_mm512_set1_ps(k.oy)),
        vwf(_mm512_set1_ps(k.wf)), vhf(_mm512_set1_ps(k.hf)), vzero(_mm512_setzero_ps()),
        vmaxc(_mm512_set1_ps(k.max_cells)), vres(_mm512_set1_ps(k.res)), vmaxr(_mm512_set1_ps(k.max_range)),
        vwidth(_mm512_set1_epi32(k.width)), vsent(_mm512_set1_epi32(k.sentinel)) {}
};

// Beams next .. next + 15 (fewer at the end) into g; false when none are left.
[[gnu::always_inline]] inline bool StartGroup(const ScanConsts& v, const float* cosb, const float* sinb, int* next,
                                              int last, ScanGroup* g) {
  if (*next >= last) {
    g->act = 0;
    return false;
  }
  const int m = std::min(16, last - *next);
  g->lanes = g->act = static_cast<__mmask16>(m == 16 ? 0xFFFFu : (1u << m) - 1u);
  g->base = *next;
  const __m512 cb = _mm512_maskz_loadu_ps(g->act, cosb + *next);
  const __m512 sb = _mm512_maskz_loadu_ps(g->act, sinb + *next);
  g->dx = _mm512_sub_ps(_mm512_mul_ps(v.vc, cb), _mm512_mul_ps(v.vs, sb));
  g->dy = _mm512_add_ps(_mm512_mul_ps(v.vs, cb), _mm512_mul_ps(v.vc, sb));
  g->px = v.vox;
  g->py = v.voy;
  g->tot = v.vzero;
  *next += m;
  return true;
}

// One sphere-tracing step of g's active lanes; the gathered clearances d (0 in finished lanes).
[[gnu::always_inline]] inline __m512 StepGroup(const ScanConsts& v, const float* edt, ScanGroup* g, __m512* t_out) {
  const __mmask16 inside = static_cast<__mmask16>(
      _mm512_cmp_ps_mask(g->px, v.vzero, _CMP_GE_OQ) & _mm512_cmp_ps_mask(g->py, v.vzero, _CMP_GE_OQ) &
      _mm512_cmp_ps_mask(g->px, v.vwf, _CMP_LT_OQ) & _mm512_cmp_ps_mask(g->py, v.vhf, _CMP_LT_OQ));
  const __m512i cell = _mm512_add_epi32(_mm512_mullo_epi32(_mm512_cvttps_epi32(g->py), v.vwidth),
                                        _mm512_cvttps_epi32(g->px));
  const __m512i idx = _mm512_mask_mov_epi32(v.vsent, inside, cell);
  const __m512 d = _mm512_mask_i32gather_ps(v.vzero, g->act, idx, edt, 4);
  const __m512 t = _mm512_add_ps(g->tot, d);
  g->px = _mm512_add_ps(g->px, _mm512_mul_ps(d, g->dx));
  g->py = _mm512_add_ps(g->py, _mm512_mul_ps(d, g->dy));
  *t_out = t;
  return d;
}

void ScanKernelAvx512(const ScanSetup& k, const float* cosb, const float* sinb, int first, int last,
                      float* ranges) {
  const ScanConsts v(k);
  ScanGroup a, b;
  int next = first;
  StartGroup(v, cosb, sinb, &next, last, &a);
  StartGroup(v, cosb, sinb, &next, last, &b);
  auto advance = [&](ScanGroup* g) {
    __m512 t;
    const __m512 d = StepGroup(v, k.edt, g, &t);
    g->tot = _mm512_mask_mov_ps(g->tot, g->act, t);  // finished lanes keep their total
    const __mmask16 done = static_cast<__mmask16>(
        g->act & (_mm512_cmp_ps_mask(d, v.vzero, _CMP_EQ_OQ) | _mm512_cmp_ps_mask(t, v.vmaxc, _CMP_GT_OQ)));
    g->act = static_cast<__mmask16>(g->act & ~done);
    if (g->act == 0) {
      _mm512_mask_storeu_ps(ranges + g->base, g->lanes, _mm512_min_ps(_mm512_mul_ps(g->tot, v.vres), v.vmaxr));
      StartGroup(v, cosb, sinb, &next, last, g);
    }
  };
  while ((a.act | b.act) != 0) {
    if (a.act != 0) advance(&a);
    if (b.act != 0) advance(&b);
  }
}
#pragma GCC diagnostic pop
#endif

// The f_res query (Lidar::MinTimeToCollision): what a kernel needs besides ScanSetup.
struct TtcSetup {
  double v, tau_max;
  const double* cosd;  // double cos of the beam angles (rdot = v cosd)
  const float* box;    // in march order: the smallest float(t) over the boxes (+inf: none)
  bool noise;
  float sigma, noise_min;
  std::uint64_t seed;
  const float* table;  // Rng::NormalTable()
};

// Beam b's time to collision from its range before noise r2 (map and boxes): the noise and clamp
// of AddNoiseBeams, then r / rdot as in StepTimeToCollision (+inf when rdot <= 0: no term).
inline double ExactBeamTtc(const TtcSetup& q, float max_range, float r2, int b) {
  float r = r2;
  if (q.noise) {
    const auto u = static_cast<std::uint32_t>(Mix64(q.seed + 0xD1B54A32D192ED03ULL * static_cast<std::uint64_t>(b)) >> 32);
    const std::uint32_t j = u >> 20;
    const float frac = static_cast<float>(u & 0xFFFFFu) * 0x1.0p-20f;
    const float z = q.table[j] + frac * (q.table[j + 1] - q.table[j]);
    r = std::clamp(r2 + q.sigma * z, 0.0f, max_range);
  }
  const double rdot = q.v * q.cosd[b];
  return rdot > 0.0 ? static_cast<double>(r) / rdot : std::numeric_limits<double>::infinity();
}

// The pruning threshold of a beam with float cos cb while the minimum is T (tv = float(T v)):
// a (lower bound of the) range r >= (tv cb)(1 + 1e-5) gives r / rdot > T despite the float
// roundings (each relative 2^-24) of tv, cb and the product.
inline float PruneThreshold(float tv, float cb) { return (tv * cb) * 1.00001f; }

// Beams order[0 .. count) with float cos / sin cosb[j], sinb[j] (in that order).
double TtcPortable(const ScanSetup& k, const TtcSetup& q, const std::int32_t* order, const float* cosb,
                   const float* sinb, int count) {
  const int first = 0, last = count;
  constexpr int W = 32;
  const float c = k.c, s = k.s, ox = k.ox, oy = k.oy, wf = k.wf, hf = k.hf;
  const int width = k.width, sentinel = k.sentinel;
  const float* edt = k.edt;
  const float max_cells = k.max_cells, res = k.res, max_range = k.max_range;
  double T = q.tau_max;
  float tv = static_cast<float>(T * q.v);
  alignas(64) float px[W], py[W], dx[W], dy[W], tot[W], cbl[W], boxl[W], r2l[W];
  int beam[W];
  int next = first, active = 0;
  auto load = [&](int l) {
    if (next < last) {
      const int j = next++;
      const int b = order[j];
      beam[l] = b;
      dx[l] = c * cosb[j] - s * sinb[j];
      dy[l] = s * cosb[j] + c * sinb[j];
      px[l] = ox;
      py[l] = oy;
      tot[l] = 0.0f;
      cbl[l] = cosb[j];
      boxl[l] = q.box[j];
      ++active;
    } else {
      beam[l] = -1;
      px[l] = -1.0f;  // outside: reads the sentinel, stays "done"
      py[l] = -1.0f;
      dx[l] = dy[l] = tot[l] = cbl[l] = boxl[l] = 0.0f;
    }
  };
  for (int l = 0; l < W; ++l) load(l);
  alignas(64) float d[W];
  alignas(64) std::uint8_t fin[W], cand[W];
  while (active > 0) {
    for (int l = 0; l < W; ++l) {
      const float fx = px[l], fy = py[l];
      const bool inside = (fx >= 0.0f) & (fy >= 0.0f) & (fx < wf) & (fy < hf);
      const int idx = inside ? static_cast<int>(fy) * width + static_cast<int>(fx) : sentinel;
      d[l] = edt[idx];
    }
    for (int l = 0; l < W; ++l) {
      const float t = tot[l] + d[l];
      px[l] += d[l] * dx[l];
      py[l] += d[l] * dy[l];
      tot[l] = t;
      const float r2 = std::min(std::min(t * res, max_range), boxl[l]);
      const float lb = std::min(std::max(r2 + q.noise_min, 0.0f), max_range);
      const bool done = (d[l] == 0.0f) | (t > max_cells);
      const bool prune = lb >= PruneThreshold(tv, cbl[l]);
      r2l[l] = r2;
      fin[l] = static_cast<std::uint8_t>(done | prune);
      cand[l] = static_cast<std::uint8_t>(done & !prune);
    }
    std::uint64_t fin_mask = 0;
    for (int l = 0; l < W; ++l) fin_mask |= static_cast<std::uint64_t>(fin[l]) << l;
    while (fin_mask != 0) {
      const int l = std::countr_zero(fin_mask);
      fin_mask &= fin_mask - 1;
      if (beam[l] < 0) continue;
      if (cand[l]) {
        const double t = ExactBeamTtc(q, max_range, r2l[l], beam[l]);
        if (t < T) {
          T = t;
          tv = static_cast<float>(T * q.v);
        }
      }
      --active;
      load(l);
    }
  }
  return T;
}

#if defined(__AVX512F__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
// TtcPortable's per-lane operations in groups of 16 consecutive beams of the march order, four
// groups interleaved, with ScanKernelAvx512's group steps (plain locals: the state stays in
// registers).
struct TtcGroup {
  ScanGroup g;
  __m512 cb, box;
};

double TtcKernelAvx512(const ScanSetup& k, const TtcSetup& q, const std::int32_t* order, const float* cosb,
                       const float* sinb, int count) {
  const ScanConsts v(k);
  const __m512 vnmin = _mm512_set1_ps(q.noise_min), vmargin = _mm512_set1_ps(1.00001f);
  double T = q.tau_max;
  __m512 vtv = _mm512_set1_ps(static_cast<float>(T * q.v));
  int next = 0;
  auto start = [&](TtcGroup* u) {
    const int at = next;
    if (StartGroup(v, cosb, sinb, &next, count, &u->g)) {
      u->cb = _mm512_maskz_loadu_ps(u->g.act, cosb + at);
      u->box = _mm512_maskz_loadu_ps(u->g.act, q.box + at);
    }
  };
  auto advance = [&](TtcGroup* u) {
    ScanGroup* g = &u->g;
    __m512 t;
    const __m512 d = StepGroup(v, k.edt, g, &t);
    g->tot = t;
    const __m512 r2 = _mm512_min_ps(_mm512_min_ps(_mm512_mul_ps(t, v.vres), v.vmaxr), u->box);
    const __m512 lb = _mm512_min_ps(_mm512_max_ps(_mm512_add_ps(r2, vnmin), v.vzero), v.vmaxr);
    const __m512 thr = _mm512_mul_ps(_mm512_mul_ps(vtv, u->cb), vmargin);
    const __mmask16 done = static_cast<__mmask16>(
        g->act & (_mm512_cmp_ps_mask(d, v.vzero, _CMP_EQ_OQ) | _mm512_cmp_ps_mask(t, v.vmaxc, _CMP_GT_OQ)));
    const __mmask16 prune = static_cast<__mmask16>(g->act & _mm512_cmp_ps_mask(lb, thr, _CMP_GE_OQ));
    const unsigned cand = static_cast<unsigned>(done & ~prune);
    if (cand != 0) {
      alignas(64) float r2v[16];
      _mm512_store_ps(r2v, r2);
      bool lowered = false;
      for (unsigned m = cand; m != 0; m &= m - 1) {
        const int l = std::countr_zero(m);
        const double tt = ExactBeamTtc(q, k.max_range, r2v[l], order[g->base + l]);
        if (tt < T) {
          T = tt;
          lowered = true;
        }
      }
      if (lowered) vtv = _mm512_set1_ps(static_cast<float>(T * q.v));
    }
    g->act = static_cast<__mmask16>(g->act & ~(done | prune));
    if (g->act == 0) start(u);
  };
  TtcGroup a, b, c, d;
  start(&a);
  start(&b);
  start(&c);
  start(&d);
  while ((a.g.act | b.g.act | c.g.act | d.g.act) != 0) {
    if (a.g.act != 0) advance(&a);
    if (b.g.act != 0) advance(&b);
    if (c.g.act != 0) advance(&c);
    if (d.g.act != 0) advance(&d);
  }
  return T;
}
#pragma GCC diagnostic pop
#endif

}  // namespace

bool Lidar::HasVectorKernel() {
#if defined(__AVX512F__)
  return true;
#else
  return false;
#endif
}

void Lidar::ScanMapBeams(const OccupancyMap& map, double x, double y, double yaw, int first, int last,
                         std::span<float> ranges) const {
#if defined(__AVX512F__)
  GTOS_CHECK(static_cast<int>(ranges.size()) == config_.beams, "range buffer size");
  GTOS_CHECK(0 <= first && first <= last && last <= config_.beams, "beam range");
  const ScanSetup k = MakeScanSetup(map, x, y, yaw, config_.max_range);
  ScanKernelAvx512(k, cos_.data(), sin_.data(), first, last, ranges.data());
#else
  ScanMapPortable(map, x, y, yaw, first, last, ranges);
#endif
}

double Lidar::MinTimeToCollision(const OccupancyMap& map, double x, double y, double yaw, double v,
                                 std::span<const OrientedBox> boxes, std::uint64_t seed, double tau_max,
                                 std::span<float> scratch) const {
  return MinTimeToCollisionImpl(map, x, y, yaw, v, boxes, seed, tau_max, scratch, false);
}

double Lidar::MinTimeToCollisionPortable(const OccupancyMap& map, double x, double y, double yaw, double v,
                                         std::span<const OrientedBox> boxes, std::uint64_t seed,
                                         double tau_max, std::span<float> scratch) const {
  return MinTimeToCollisionImpl(map, x, y, yaw, v, boxes, seed, tau_max, scratch, true);
}

double Lidar::MinTimeToCollisionImpl(const OccupancyMap& map, double x, double y, double yaw, double v,
                                     std::span<const OrientedBox> boxes, std::uint64_t seed, double tau_max,
                                     std::span<float> scratch, bool portable) const {
  GTOS_CHECK(static_cast<int>(scratch.size()) == config_.beams, "scratch buffer size");
  if (!(v > 0.0)) return tau_max;  // no beam closes
  const int first = forward_begin_, last = forward_end_;
  // The boxes' ranges per beam, stored in march order (scratch[j] for beam ttc_order_[j]):
  // CastBoxes on +inf gives the smallest float(t) over the boxes, and CastBoxes on a map range r
  // gives min(r, that) (both floats).
  const int count = static_cast<int>(ttc_order_.size());
  std::fill(scratch.begin(), scratch.begin() + count, std::numeric_limits<float>::infinity());
  CastBoxesInto(x, y, yaw, boxes, first, last, scratch.data(), ttc_slot_.data());
  const ScanSetup k = MakeScanSetup(map, x, y, yaw, config_.max_range);
  TtcSetup q;
  q.v = v;
  q.tau_max = tau_max;
  q.cosd = cosd_.data();
  q.box = scratch.data();
  q.noise = config_.noise_std != 0.0;
  q.sigma = static_cast<float>(config_.noise_std);
  q.noise_min = noise_min_;
  q.seed = seed;
  q.table = Rng::NormalTable();
#if defined(__AVX512F__)
  if (!portable) return TtcKernelAvx512(k, q, ttc_order_.data(), ttc_cos_.data(), ttc_sin_.data(), count);
#else
  (void)portable;
#endif
  return TtcPortable(k, q, ttc_order_.data(), ttc_cos_.data(), ttc_sin_.data(), count);
}

void Lidar::ScanMapPortable(const OccupancyMap& map, double x, double y, double yaw, int first, int last,
                            std::span<float> ranges) const {
  GTOS_CHECK(static_cast<int>(ranges.size()) == config_.beams, "range buffer size");
  GTOS_CHECK(0 <= first && first <= last && last <= config_.beams, "beam range");
  constexpr int W = 32;
  const ScanSetup k = MakeScanSetup(map, x, y, yaw, config_.max_range);
  const float c = k.c, s = k.s, ox = k.ox, oy = k.oy, wf = k.wf, hf = k.hf;
  const int width = k.width, sentinel = k.sentinel;
  const float* edt = k.edt;
  const float max_cells = k.max_cells, res = k.res, max_range = k.max_range;
  const int n = last;

  alignas(64) float px[W], py[W], dx[W], dy[W], tot[W];
  int beam[W];
  int next = first, active = 0;
  auto load = [&](int l) {
    if (next < n) {
      const int b = next++;
      beam[l] = b;
      dx[l] = c * cos_[b] - s * sin_[b];
      dy[l] = s * cos_[b] + c * sin_[b];
      px[l] = ox;
      py[l] = oy;
      tot[l] = 0.0f;
      ++active;
    } else {
      beam[l] = -1;
      px[l] = -1.0f;  // outside: reads the sentinel, stays "done"
      py[l] = -1.0f;
      dx[l] = dy[l] = tot[l] = 0.0f;
    }
  };
  for (int l = 0; l < W; ++l) load(l);
  alignas(64) float d[W];
  alignas(64) std::uint8_t done[W];
  while (active > 0) {
    // Gather (vectorizes to masked gathers with -march=native), then advance.
    for (int l = 0; l < W; ++l) {
      const float fx = px[l], fy = py[l];
      const bool inside = (fx >= 0.0f) & (fy >= 0.0f) & (fx < wf) & (fy < hf);
      const int idx = inside ? static_cast<int>(fy) * width + static_cast<int>(fx) : sentinel;
      d[l] = edt[idx];
    }
    for (int l = 0; l < W; ++l) {
      const float t = tot[l] + d[l];
      px[l] += d[l] * dx[l];
      py[l] += d[l] * dy[l];
      tot[l] = t;
      done[l] = static_cast<std::uint8_t>((d[l] == 0.0f) | (t > max_cells));
    }
    std::uint64_t done_mask = 0;
    for (int l = 0; l < W; ++l) done_mask |= static_cast<std::uint64_t>(done[l]) << l;
    while (done_mask != 0) {
      const int l = std::countr_zero(done_mask);
      done_mask &= done_mask - 1;
      if (beam[l] < 0) continue;
      ranges[static_cast<std::size_t>(beam[l])] = std::min(tot[l] * res, max_range);
      --active;
      load(l);
    }
  }
}

void Lidar::ScanMapNaive(const OccupancyMap& map, double x, double y, double yaw,
                         std::span<float> ranges, double step_cells) const {
  GTOS_CHECK(static_cast<int>(ranges.size()) == config_.beams, "range buffer size");
  const double step = step_cells * map.resolution();
  for (int i = 0; i < config_.beams; ++i) {
    const double a = yaw + angles_[i];
    const double ca = std::cos(a), sa = std::sin(a);
    double r = 0.0;
    while (r < config_.max_range && !map.OccupiedAt(x + r * ca, y + r * sa)) r += step;
    ranges[i] = static_cast<float>(std::min(r, config_.max_range));
  }
}

namespace {

// Distance along the ray (origin o, unit direction u) to the box, or +inf; slab method in the
// box frame (cb, sb: cos and sin of the box yaw). Returns inf when the origin is inside the box.
double RayBox(double ox, double oy, double ux, double uy, const OrientedBox& b, double cb, double sb) {
  const double rx = ox - b.x, ry = oy - b.y;
  const double lx = cb * rx + sb * ry, ly = -sb * rx + cb * ry;  // origin in the box frame
  const double dx = cb * ux + sb * uy, dy = -sb * ux + cb * uy;
  const double hx = 0.5 * b.length, hy = 0.5 * b.width;
  double t0 = -std::numeric_limits<double>::infinity(), t1 = std::numeric_limits<double>::infinity();
  const double o[2] = {lx, ly}, d[2] = {dx, dy}, hh[2] = {hx, hy};
  for (int k = 0; k < 2; ++k) {
    if (std::fabs(d[k]) < 1e-15) {
      if (o[k] < -hh[k] || o[k] > hh[k]) return std::numeric_limits<double>::infinity();
    } else {
      double a = (-hh[k] - o[k]) / d[k], c = (hh[k] - o[k]) / d[k];
      if (a > c) std::swap(a, c);
      t0 = std::max(t0, a);
      t1 = std::min(t1, c);
    }
  }
  if (t0 > t1 || t1 < 0.0 || t0 < 0.0) return std::numeric_limits<double>::infinity();
  return t0;
}

}  // namespace

void Lidar::CastBoxesBeams(double x, double y, double yaw, std::span<const OrientedBox> boxes, int first,
                           int last, std::span<float> ranges) const {
  GTOS_CHECK(static_cast<int>(ranges.size()) == config_.beams, "range buffer size");
  CastBoxesInto(x, y, yaw, boxes, first, last, ranges.data(), nullptr);
}

void Lidar::CastBoxesInto(double x, double y, double yaw, std::span<const OrientedBox> boxes, int first,
                          int last, float* out, const std::int32_t* slot) const {
  const int n = config_.beams;
  GTOS_CHECK(0 <= first && first <= last && last <= n, "beam range");
  const double inc = config_.fov / (n - 1);
  for (const OrientedBox& b : boxes) {
    // Angular span of the corners relative to the beam fan, around the direction to the centre.
    const double cb = std::cos(b.yaw), sb = std::sin(b.yaw);
    const double center_angle = WrapToPi(std::atan2(b.y - y, b.x - x) - yaw);
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (int k = 0; k < 4; ++k) {
      const double ex = (k & 1 ? 0.5 : -0.5) * b.length, ey = (k & 2 ? 0.5 : -0.5) * b.width;
      const double cx = b.x + cb * ex - sb * ey, cy = b.y + sb * ex + cb * ey;
      const double a = WrapToPi(std::atan2(cy - y, cx - x) - yaw - center_angle);
      lo = std::min(lo, a);
      hi = std::max(hi, a);
    }
    if (hi - lo >= kPi) continue;  // origin inside or on the box: nothing meaningful to cast
    lo += center_angle;
    hi += center_angle;
    const int i0 = std::max(first, static_cast<int>(std::floor((lo + config_.fov / 2.0) / inc)));
    const int i1 = std::min(last - 1, static_cast<int>(std::ceil((hi + config_.fov / 2.0) / inc)));
    const double cy = std::cos(yaw), sy = std::sin(yaw);
    for (int i = i0; i <= i1; ++i) {
      const double ca = cosd_[i], sa = sind_[i];
      const double t = RayBox(x, y, cy * ca - sy * sa, sy * ca + cy * sa, b, cb, sb);
      float& r = out[slot ? slot[i] : i];
      if (t < r) r = static_cast<float>(t);
    }
  }
}

namespace {

// Rng::NormalFromBits of each beam's 32 bits u (the high half of Mix64(seed + golden i)), times
// sigma, added and clamped to [0, max_range] (std::clamp's results). Restrict pointers and 64-bit
// table indices: the loop vectorizes with gathers.
void AddNoiseLoop(std::uint64_t seed, int first, int last, float sigma, float max_range, float* __restrict r,
                  const float* __restrict table) {
  for (int i = first; i < last; ++i) {
    const std::uint64_t h = Mix64(seed + 0xD1B54A32D192ED03ULL * static_cast<std::uint64_t>(i));
    const auto j = static_cast<std::int64_t>(h >> 52);  // u >> 20
    const float frac = static_cast<float>(static_cast<std::int64_t>((h >> 32) & 0xFFFFFu)) * 0x1.0p-20f;
    const float t0 = table[j], t1 = table[j + 1];
    const float z = t0 + frac * (t1 - t0);
    const float v = r[i] + sigma * z;
    r[i] = v < 0.0f ? 0.0f : (max_range < v ? max_range : v);
  }
}

}  // namespace

void Lidar::AddNoiseBeams(std::uint64_t seed, int first, int last, std::span<float> ranges) const {
  GTOS_CHECK(static_cast<int>(ranges.size()) == config_.beams, "range buffer size");
  GTOS_CHECK(0 <= first && first <= last && last <= config_.beams, "beam range");
  if (config_.noise_std == 0.0) return;
  AddNoiseLoop(seed, first, last, static_cast<float>(config_.noise_std), static_cast<float>(config_.max_range),
               ranges.data(), Rng::NormalTable());
}

void ScanGymReplica(const OccupancyMap& map, double x, double y, double yaw, int beams, double fov,
                    double max_range, std::span<double> ranges) {
  constexpr int kThetaDis = 2000;
  constexpr double kEps = 0.0001;
  static const auto tables = [] {
    std::vector<double> sines(kThetaDis), cosines(kThetaDis);
    const double step = kTwoPi / (kThetaDis - 1);  // np.linspace(0, 2pi, 2000)
    for (int i = 0; i < kThetaDis; ++i) {
      const double t = i == kThetaDis - 1 ? kTwoPi : i * step;
      sines[i] = std::sin(t);
      cosines[i] = std::cos(t);
    }
    return std::make_pair(sines, cosines);
  }();
  const double res = map.resolution();
  const double oc = std::cos(map.origin_yaw()), os = std::sin(map.origin_yaw());
  const double wlim = map.width() * res, hlim = map.height() * res;
  auto dist = [&](double px, double py) {
    const double xt = px - map.origin_x(), yt = py - map.origin_y();
    const double xr = xt * oc + yt * os, yr = -xt * os + yt * oc;
    std::int64_t idx;
    if (xr < 0 || xr >= wlim || yr < 0 || yr >= hlim) {
      idx = map.sentinel_index() - 1;  // the gym's dt[-1, -1]
    } else {
      idx = static_cast<std::int64_t>(yr / res) * map.width() + static_cast<std::int64_t>(xr / res);
    }
    return res * static_cast<double>(map.DistanceCells(idx));
  };
  const double inc = kThetaDis * (fov / (beams - 1)) / kTwoPi;
  double q = kThetaDis * (yaw - fov / 2.0) / kTwoPi;
  q = std::fmod(q, static_cast<double>(kThetaDis));
  while (q < 0) q += kThetaDis;
  for (int i = 0; i < beams; ++i) {
    const int ti = static_cast<int>(q);
    const double s = tables.first[ti], c = tables.second[ti];
    double px = x, py = y;
    double d = dist(px, py);
    double total = d;
    while (d > kEps && total <= max_range) {
      px += d * c;
      py += d * s;
      d = dist(px, py);
      total += d;
    }
    ranges[i] = std::min(total, max_range);
    q += inc;
    while (q >= kThetaDis) q -= kThetaDis;
  }
}

}  // namespace gtos
