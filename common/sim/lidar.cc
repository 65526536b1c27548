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
  iota_.resize(n);
  for (int i = 0; i < n; ++i) {
    angles_[i] = -config_.fov / 2.0 + i * inc;
    cosd_[i] = std::cos(angles_[i]);
    sind_[i] = std::sin(angles_[i]);
    cos_[i] = static_cast<float>(cosd_[i]);
    sin_[i] = static_cast<float>(sind_[i]);
    iota_[i] = i;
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
  for (int b : ttc_order_) {
    ttc_cos_.push_back(cos_[b]);
    ttc_sin_.push_back(sin_[b]);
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
// 16 lanes per group, G groups interleaved (independent gathers in flight). Per lane exactly the
// portable kernel's operations: direction c cos - s sin, s cos + c sin; then repeatedly
// d = edt[cell], t = tot + d, p += d * dir; done when d == 0 or t > max_cells; range
// min(t * res, max_range).
template <int G>
void ScanKernelAvx512(const ScanSetup& k, const float* cosb, const float* sinb, const std::int32_t* iota,
                      int first, int last, float* ranges) {
  const __m512 vc = _mm512_set1_ps(k.c), vs = _mm512_set1_ps(k.s);
  const __m512 vox = _mm512_set1_ps(k.ox), voy = _mm512_set1_ps(k.oy);
  const __m512 vwf = _mm512_set1_ps(k.wf), vhf = _mm512_set1_ps(k.hf);
  const __m512 vzero = _mm512_setzero_ps(), vmaxc = _mm512_set1_ps(k.max_cells);
  const __m512 vres = _mm512_set1_ps(k.res), vmaxr = _mm512_set1_ps(k.max_range);
  const __m512i vwidth = _mm512_set1_epi32(k.width), vsent = _mm512_set1_epi32(k.sentinel);
  __m512 px[G], py[G], dx[G], dy[G], tot[G];
  __m512i beam[G];
  __mmask16 act[G];
  int next = first;
  // The next up to 16 beams into the lanes of `want` (lowest lanes first); returns the lanes filled.
  auto refill = [&](int g, __mmask16 want) -> __mmask16 {
    const int avail = last - next;
    if (avail <= 0) return 0;
    while (std::popcount(static_cast<unsigned>(want)) > avail) {
      want = static_cast<__mmask16>(want & ~(1u << (31 - std::countl_zero(static_cast<unsigned>(want)))));
    }
    // Register-form expands of full loads (the memory forms are slow on some cores).
    const __mmask16 in_range = avail >= 16 ? static_cast<__mmask16>(0xFFFF) : static_cast<__mmask16>((1u << avail) - 1u);
    beam[g] = _mm512_mask_expand_epi32(beam[g], want, _mm512_maskz_loadu_epi32(in_range, iota + next));
    const __m512 cb = _mm512_maskz_expand_ps(want, _mm512_maskz_loadu_ps(in_range, cosb + next));
    const __m512 sb = _mm512_maskz_expand_ps(want, _mm512_maskz_loadu_ps(in_range, sinb + next));
    dx[g] = _mm512_mask_mov_ps(dx[g], want, _mm512_sub_ps(_mm512_mul_ps(vc, cb), _mm512_mul_ps(vs, sb)));
    dy[g] = _mm512_mask_mov_ps(dy[g], want, _mm512_add_ps(_mm512_mul_ps(vs, cb), _mm512_mul_ps(vc, sb)));
    px[g] = _mm512_mask_mov_ps(px[g], want, vox);
    py[g] = _mm512_mask_mov_ps(py[g], want, voy);
    tot[g] = _mm512_mask_mov_ps(tot[g], want, vzero);
    next += std::popcount(static_cast<unsigned>(want));
    return want;
  };
  bool any = false;
  for (int g = 0; g < G; ++g) {
    px[g] = py[g] = dx[g] = dy[g] = tot[g] = vzero;
    beam[g] = _mm512_setzero_si512();
    act[g] = refill(g, static_cast<__mmask16>(0xFFFF));
    any |= act[g] != 0;
  }
  while (any) {
    any = false;
    for (int g = 0; g < G; ++g) {
      if (act[g] == 0) continue;
      const __mmask16 inside = static_cast<__mmask16>(
          _mm512_cmp_ps_mask(px[g], vzero, _CMP_GE_OQ) & _mm512_cmp_ps_mask(py[g], vzero, _CMP_GE_OQ) &
          _mm512_cmp_ps_mask(px[g], vwf, _CMP_LT_OQ) & _mm512_cmp_ps_mask(py[g], vhf, _CMP_LT_OQ));
      const __m512i cell = _mm512_add_epi32(_mm512_mullo_epi32(_mm512_cvttps_epi32(py[g]), vwidth),
                                            _mm512_cvttps_epi32(px[g]));
      const __m512i idx = _mm512_mask_mov_epi32(vsent, inside, cell);
      const __m512 d = _mm512_mask_i32gather_ps(vzero, act[g], idx, k.edt, 4);
      const __m512 t = _mm512_add_ps(tot[g], d);
      px[g] = _mm512_add_ps(px[g], _mm512_mul_ps(d, dx[g]));
      py[g] = _mm512_add_ps(py[g], _mm512_mul_ps(d, dy[g]));
      tot[g] = t;
      const __mmask16 done = static_cast<__mmask16>(
          act[g] & (_mm512_cmp_ps_mask(d, vzero, _CMP_EQ_OQ) | _mm512_cmp_ps_mask(t, vmaxc, _CMP_GT_OQ)));
      if (done != 0) {
        _mm512_mask_i32scatter_ps(ranges, done, beam[g], _mm512_min_ps(_mm512_mul_ps(t, vres), vmaxr), 4);
        act[g] = static_cast<__mmask16>((act[g] & ~done) | refill(g, done));
      }
      any |= act[g] != 0;
    }
  }
}
#pragma GCC diagnostic pop
#endif

// The f_res query (Lidar::MinTimeToCollision): what a kernel needs besides ScanSetup.
struct TtcSetup {
  double v, tau_max;
  const double* cosd;  // double cos of the beam angles (rdot = v cosd)
  const float* box;    // per beam: the smallest float(t) over the boxes (+inf: none)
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
      boxl[l] = q.box[b];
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
// TtcPortable's per-lane operations in 16-lane groups (G interleaved), as ScanKernelAvx512.
template <int G>
double TtcKernelAvx512(const ScanSetup& k, const TtcSetup& q, const std::int32_t* order, const float* cosb,
                       const float* sinb, int count) {
  const int first = 0, last = count;
  const __m512 vc = _mm512_set1_ps(k.c), vs = _mm512_set1_ps(k.s);
  const __m512 vox = _mm512_set1_ps(k.ox), voy = _mm512_set1_ps(k.oy);
  const __m512 vwf = _mm512_set1_ps(k.wf), vhf = _mm512_set1_ps(k.hf);
  const __m512 vzero = _mm512_setzero_ps(), vmaxc = _mm512_set1_ps(k.max_cells);
  const __m512 vres = _mm512_set1_ps(k.res), vmaxr = _mm512_set1_ps(k.max_range);
  const __m512 vnmin = _mm512_set1_ps(q.noise_min), vmargin = _mm512_set1_ps(1.00001f);
  const __m512i vwidth = _mm512_set1_epi32(k.width), vsent = _mm512_set1_epi32(k.sentinel);
  double T = q.tau_max;
  __m512 vtv = _mm512_set1_ps(static_cast<float>(T * q.v));
  __m512 px[G], py[G], dx[G], dy[G], tot[G], cbl[G], boxl[G];
  __m512i beam[G];
  __mmask16 act[G];
  int next = first;
  auto refill = [&](int g, __mmask16 want) -> __mmask16 {
    const int avail = last - next;
    if (avail <= 0) return 0;
    while (std::popcount(static_cast<unsigned>(want)) > avail) {
      want = static_cast<__mmask16>(want & ~(1u << (31 - std::countl_zero(static_cast<unsigned>(want)))));
    }
    beam[g] = _mm512_mask_expandloadu_epi32(beam[g], want, order + next);
    const __m512 cb = _mm512_maskz_expandloadu_ps(want, cosb + next);
    const __m512 sb = _mm512_maskz_expandloadu_ps(want, sinb + next);
    cbl[g] = _mm512_mask_mov_ps(cbl[g], want, cb);
    boxl[g] = _mm512_mask_i32gather_ps(boxl[g], want, beam[g], q.box, 4);
    dx[g] = _mm512_mask_mov_ps(dx[g], want, _mm512_sub_ps(_mm512_mul_ps(vc, cb), _mm512_mul_ps(vs, sb)));
    dy[g] = _mm512_mask_mov_ps(dy[g], want, _mm512_add_ps(_mm512_mul_ps(vs, cb), _mm512_mul_ps(vc, sb)));
    px[g] = _mm512_mask_mov_ps(px[g], want, vox);
    py[g] = _mm512_mask_mov_ps(py[g], want, voy);
    tot[g] = _mm512_mask_mov_ps(tot[g], want, vzero);
    next += std::popcount(static_cast<unsigned>(want));
    return want;
  };
  bool any = false;
  for (int g = 0; g < G; ++g) {
    px[g] = py[g] = dx[g] = dy[g] = tot[g] = cbl[g] = boxl[g] = vzero;
    beam[g] = _mm512_setzero_si512();
    act[g] = refill(g, static_cast<__mmask16>(0xFFFF));
    any |= act[g] != 0;
  }
  while (any) {
    any = false;
    for (int g = 0; g < G; ++g) {
      if (act[g] == 0) continue;
      const __mmask16 inside = static_cast<__mmask16>(
          _mm512_cmp_ps_mask(px[g], vzero, _CMP_GE_OQ) & _mm512_cmp_ps_mask(py[g], vzero, _CMP_GE_OQ) &
          _mm512_cmp_ps_mask(px[g], vwf, _CMP_LT_OQ) & _mm512_cmp_ps_mask(py[g], vhf, _CMP_LT_OQ));
      const __m512i cell = _mm512_add_epi32(_mm512_mullo_epi32(_mm512_cvttps_epi32(py[g]), vwidth),
                                            _mm512_cvttps_epi32(px[g]));
      const __m512i idx = _mm512_mask_mov_epi32(vsent, inside, cell);
      const __m512 d = _mm512_mask_i32gather_ps(vzero, act[g], idx, k.edt, 4);
      const __m512 t = _mm512_add_ps(tot[g], d);
      px[g] = _mm512_add_ps(px[g], _mm512_mul_ps(d, dx[g]));
      py[g] = _mm512_add_ps(py[g], _mm512_mul_ps(d, dy[g]));
      tot[g] = t;
      const __m512 r2 = _mm512_min_ps(_mm512_min_ps(_mm512_mul_ps(t, vres), vmaxr), boxl[g]);
      const __m512 lb = _mm512_min_ps(_mm512_max_ps(_mm512_add_ps(r2, vnmin), vzero), vmaxr);
      const __m512 thr = _mm512_mul_ps(_mm512_mul_ps(vtv, cbl[g]), vmargin);
      const __mmask16 done = static_cast<__mmask16>(
          act[g] & (_mm512_cmp_ps_mask(d, vzero, _CMP_EQ_OQ) | _mm512_cmp_ps_mask(t, vmaxc, _CMP_GT_OQ)));
      const __mmask16 prune = static_cast<__mmask16>(act[g] & _mm512_cmp_ps_mask(lb, thr, _CMP_GE_OQ));
      const __mmask16 fin = static_cast<__mmask16>(done | prune);
      if (fin != 0) {
        const unsigned cand = static_cast<unsigned>(done & ~prune);
        if (cand != 0) {
          alignas(64) float r2v[16];
          alignas(64) std::int32_t bv[16];
          _mm512_store_ps(r2v, r2);
          _mm512_store_si512(bv, beam[g]);
          bool lowered = false;
          for (unsigned m = cand; m != 0; m &= m - 1) {
            const int l = std::countr_zero(m);
            const double tt = ExactBeamTtc(q, k.max_range, r2v[l], bv[l]);
            if (tt < T) {
              T = tt;
              lowered = true;
            }
          }
          if (lowered) vtv = _mm512_set1_ps(static_cast<float>(T * q.v));
        }
        act[g] = static_cast<__mmask16>((act[g] & ~fin) | refill(g, fin));
      }
      any |= act[g] != 0;
    }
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
  ScanKernelAvx512<2>(k, cos_.data(), sin_.data(), iota_.data(), first, last, ranges.data());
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
  // The boxes' ranges per beam: CastBoxes on +inf gives the smallest float(t) over the boxes,
  // and CastBoxes on a map range r gives min(r, that) (both floats).
  std::fill(scratch.begin() + first, scratch.begin() + last, std::numeric_limits<float>::infinity());
  CastBoxesBeams(x, y, yaw, boxes, first, last, scratch);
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
  const int count = static_cast<int>(ttc_order_.size());
#if defined(__AVX512F__)
  if (!portable) return TtcKernelAvx512<2>(k, q, ttc_order_.data(), ttc_cos_.data(), ttc_sin_.data(), count);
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
  const int n = config_.beams;
  GTOS_CHECK(static_cast<int>(ranges.size()) == n, "range buffer size");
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
      if (t < ranges[i]) ranges[i] = static_cast<float>(t);
    }
  }
}

void Lidar::AddNoiseBeams(std::uint64_t seed, int first, int last, std::span<float> ranges) const {
  GTOS_CHECK(static_cast<int>(ranges.size()) == config_.beams, "range buffer size");
  GTOS_CHECK(0 <= first && first <= last && last <= config_.beams, "beam range");
  if (config_.noise_std == 0.0) return;
  const float sigma = static_cast<float>(config_.noise_std);
  const float max_range = static_cast<float>(config_.max_range);
  float* r = ranges.data();
  const float* table = Rng::NormalTable();
  for (std::size_t i = static_cast<std::size_t>(first); i < static_cast<std::size_t>(last); ++i) {
    // Rng::NormalFromBits of the beam's 32 bits, with the table hoisted out of the loop.
    const auto u = static_cast<std::uint32_t>(Mix64(seed + 0xD1B54A32D192ED03ULL * i) >> 32);
    const std::uint32_t j = u >> 20;
    const float frac = static_cast<float>(u & 0xFFFFFu) * 0x1.0p-20f;
    const float z = table[j] + frac * (table[j + 1] - table[j]);
    r[i] = std::clamp(r[i] + sigma * z, 0.0f, max_range);
  }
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
