// Internal to the core: a SpacingMap as the sampler reads it. The radius r(x) at a point, and
// bounds of r over a box from the texels whose interpolation support meets it (the covers'
// tests, SAMPLER.md "Variable density"). Plain IEEE arithmetic only (sqrt and a cube root
// written out), so that r(x) is the same double on every machine.
#pragma once

#include <pdsgen/sampler.h>

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <utility>

#if defined(__SSE2__) && !defined(PDSGEN_NO_SIMD)
#include <emmintrin.h>
#endif

namespace pdsgen::detail {

// The cube roots of x[0..N) > 0 (finite) from + - * / only, within a few ulp (tested against
// std::cbrt): the exponent is split off by its bits, then Newton's iteration on the mantissa.
// The values' steps are interleaved, so that their divisions overlap; each value takes the same
// steps as alone (plain_cbrt).
template <int N>
inline void plain_cbrt_n(const double* x, double* root) {
  double m[N], y[N], power[N], scale[N];
  for (int n = 0; n < N; ++n) {
    double v = x[n];
    assert(v > 0 && v <= std::numeric_limits<double>::max());
    // Denormals first become normal numbers (2^54 = (2^18)^3).
    scale[n] = 1.0;
    if (v < 0x1.0p-1000) {
      v *= 0x1.0p54;
      scale[n] = 0x1.0p-18;
    }
    std::uint64_t bits;
    std::memcpy(&bits, &v, sizeof bits);
    const int exponent = static_cast<int>((bits >> 52) & 0x7ff) - 1023;
    // v = m * 2^(3k) with m in [1, 8): its cube root is cbrt(m) * 2^k.
    const int k = exponent >= 0 ? exponent / 3 : -((-exponent + 2) / 3);
    const std::uint64_t mantissa_bits = (bits & 0x000fffffffffffffULL) |
                                        (static_cast<std::uint64_t>(exponent - 3 * k + 1023) << 52);
    std::memcpy(&m[n], &mantissa_bits, sizeof m[n]);
    // 2^k from its bits (-340 <= k <= 341, a normal number): what halving or doubling 1 gives.
    const std::uint64_t power_bits = static_cast<std::uint64_t>(k + 1023) << 52;
    std::memcpy(&power[n], &power_bits, sizeof power[n]);
    // A first guess of cbrt on [1, 8) within 0.54 % (a quartic fitted to it); three Newton
    // steps take that below an ulp (the error squares at each step: 3e-5, 8e-10, 6e-19).
    y[n] = (((-0.0003469858062649879 * m[n] + 0.007965309291829058) * m[n] - 0.07332150805410322) *
                m[n] +
            0.42290942187970626) *
               m[n] +
           0.6481279101803055;
  }
  for (int i = 0; i < 3; ++i) {
    for (int n = 0; n < N; ++n) y[n] -= (y[n] * y[n] * y[n] - m[n]) / (3.0 * y[n] * y[n]);
  }
  for (int n = 0; n < N; ++n) root[n] = y[n] * power[n] * scale[n];
}

inline double plain_cbrt(double x) {
  double root;
  plain_cbrt_n<1>(&x, &root);
  return root;
}

#if defined(__SSE2__) && !defined(PDSGEN_NO_SIMD)
// plain_cbrt_n()'s steps for the two lanes of x, the same doubles: the exponent split off by
// 64-bit shifts, and k = floor((E - 1023) / 3) for the biased exponent E as floor(E / 3) - 341
// (1023 = 3 * 341), floor(E / 3) as (43691 E) >> 17 (exact for E < 2^16; 3 * 43691 = 2^17 + 1).
inline __m128d plain_cbrt_2(__m128d x) {
  const __m128d small = _mm_cmplt_pd(x, _mm_set1_pd(0x1.0p-1000));
  const __m128d v =
      _mm_or_pd(_mm_andnot_pd(small, x), _mm_and_pd(small, _mm_mul_pd(x, _mm_set1_pd(0x1.0p54))));
  const __m128d scale =
      _mm_or_pd(_mm_andnot_pd(small, _mm_set1_pd(1.0)), _mm_and_pd(small, _mm_set1_pd(0x1.0p-18)));
  const __m128i bits = _mm_castpd_si128(v);
  const __m128i e = _mm_srli_epi64(bits, 52);  // v > 0: no sign bit
  const __m128i q = _mm_srli_epi64(_mm_mul_epu32(e, _mm_set1_epi32(43691)), 17);
  // m's exponent is that of 2^(E - 3 floor(E / 3)), 2^k's k + 1023 = floor(E / 3) + 682.
  const __m128i rest = _mm_sub_epi64(e, _mm_add_epi64(q, _mm_add_epi64(q, q)));
  const __m128d m = _mm_castsi128_pd(
      _mm_or_si128(_mm_and_si128(bits, _mm_set1_epi64x(0x000fffffffffffffLL)),
                   _mm_slli_epi64(_mm_add_epi64(rest, _mm_set1_epi64x(1023)), 52)));
  const __m128d power =
      _mm_castsi128_pd(_mm_slli_epi64(_mm_add_epi64(q, _mm_set1_epi64x(682)), 52));
  const auto times = [](__m128d a, double c) { return _mm_mul_pd(_mm_set1_pd(c), a); };
  __m128d y = _mm_add_pd(times(m, -0.0003469858062649879), _mm_set1_pd(0.007965309291829058));
  y = _mm_sub_pd(_mm_mul_pd(y, m), _mm_set1_pd(0.07332150805410322));
  y = _mm_add_pd(_mm_mul_pd(y, m), _mm_set1_pd(0.42290942187970626));
  y = _mm_add_pd(_mm_mul_pd(y, m), _mm_set1_pd(0.6481279101803055));
  for (int i = 0; i < 3; ++i) {
    const __m128d cube = _mm_mul_pd(_mm_mul_pd(y, y), y);
    y = _mm_sub_pd(y, _mm_div_pd(_mm_sub_pd(cube, m), _mm_mul_pd(times(y, 3.0), y)));
  }
  return _mm_mul_pd(_mm_mul_pd(y, power), scale);
}
#endif

// r from a density value w > 0: radius / w^(1/d), capped at radius_max.
inline double density_radius(int dimension, double radius, double radius_max, double w) {
  const double root = dimension == 2 ? std::sqrt(w) : plain_cbrt(w);
  return std::min(radius / root, radius_max);
}

// fixed_grid_extremes()' sizes as a type: positions and texels per axis.
template <int P0, int P1, int P2, int T0, int T1, int T2>
struct FixedGrid {
  static constexpr int p0 = P0, p1 = P1, p2 = P2, t0 = T0, t1 = T1, t2 = T2;
};

template <int D>
class SpacingField {
 public:
  static constexpr double kNoPoint = std::numeric_limits<double>::infinity();

  // params.spacing is set and params.validate() passed; radius_max is the map's resolved cap.
  SpacingField(const SamplerParams& params, double radius_max)
      : map_(*params.spacing),
        radius_(params.radius),
        radius_max_(radius_max),
        density_(params.spacing->kind == SpacingKind::density),
        periodic_(params.boundary == Boundary::periodic) {
    std::size_t stride = 1;
    for (int a = 0; a < D; ++a) {
      n_[a] = static_cast<std::int64_t>(map_.size[a]);
      texel_[a] = params.extent[a] / static_cast<double>(n_[a]);
      inverse_texel_[a] = 1 / texel_[a];
      stride_[a] = stride;
      stride *= map_.size[a];
    }
  }

  // r at the point x (box coordinates, in [0, extent)), or kNoPoint where the interpolated
  // density is 0.
  double radius_at(const double* x) const { return to_radius(value_at(x)); }

  // A lower and an upper bound of r over the box [lo, hi] (box coordinates); the lower one is
  // kNoPoint when the density is 0 on the whole box (no point can be kept there). The
  // interpolated value is multilinear between texel centres, so over the box its extremes lie
  // at the points whose every coordinate is a face of the box or a texel centre inside it: a
  // small box takes them all (2^d of them when no centre lies inside), and the bound tends to r
  // itself as the box shrinks, which refinement needs. A large box takes the extremes of the
  // texels whose interpolation support meets it instead. r falls as the density rises.
  std::pair<double, double> bounds(const double* lo, const double* hi) const {
    double least = kNoPoint, most = -kNoPoint;
    const auto take = [&](double v) {
      least = std::min(least, v);
      most = std::max(most, v);
    };
    std::int64_t first[D], inside[D];
    std::int64_t points = 1;
    for (int a = 0; a < D; ++a) {
      centres_inside(texel_u(a, lo[a]), texel_u(a, hi[a]), first[a], inside[a]);
      points *= inside[a] + 2;
    }
    if (points <= kMostCandidates) {
      // Each axis' terms once, then value_at's interpolation at each candidate.
      AxisTerm term[D][kMostCandidates];
      for (int a = 0; a < D; ++a) {
        for (int k = 0; k < inside[a] + 2; ++k) {
          term[a][k] = axis_term(a, k == 0 ? lo[a] : k == 1 ? hi[a] : centre(a, first[a] + k - 2));
        }
      }
      std::int64_t k[D] = {};
      for (;;) {
        const AxisTerm* terms[D];
        for (int a = 0; a < D; ++a) terms[a] = &term[a][k[a]];
        take(interpolate(terms));
        int a = 0;
        while (a < D && ++k[a] == inside[a] + 2) k[a++] = 0;
        if (a == D) break;
      }
    } else {
      for_each_texel(lo, hi, take);
    }
    return radius_range(least, most);
  }

  // bounds() of every box of a product grid: on axis a the boxes span [lo[a][i], hi[a][i]] for
  // i < count (at most kMostGridBoxes), and box i_0 + count i_1 (+ count^2 i_2) goes to out[].
  // The same values as bounds() of each box: a box takes the same candidates, each interpolated
  // from the same terms (min and max do not depend on their order), but the boxes share them:
  // each axis' positions (faces and texel centres, a face that two boxes share once) get their
  // terms once, and each point of the positions' grid its value once.
  static constexpr int kMostGridBoxes = 8;
  void grid_bounds(const double (*lo)[kMostGridBoxes], const double (*hi)[kMostGridBoxes],
                   int count, std::pair<double, double>* out) const {
    assert(count >= 1 && count <= kMostGridBoxes);
    // Per axis: its positions in order, and each box's candidates as indices into them.
    constexpr int kMostPositions = kMostGridBoxes * 4;
    AxisTerm term[D][kMostPositions];
    double position[D][kMostPositions];
    int positions[D];
    int candidate[D][kMostGridBoxes][kMostCandidates];
    int candidates[D][kMostGridBoxes];
    const auto each_box = [&] {
      int boxes = 1;
      for (int a = 0; a < D; ++a) boxes *= count;
      for (int box = 0; box < boxes; ++box) {
        double box_lo[D], box_hi[D];
        for (int a = 0, rest = box; a < D; ++a, rest /= count) {
          box_lo[a] = lo[a][rest % count];
          box_hi[a] = hi[a][rest % count];
        }
        out[box] = bounds(box_lo, box_hi);
      }
    };
    std::int64_t grid = 1;
    for (int a = 0; a < D; ++a) {
      int n = 0;
      const auto add = [&](double x) {
        // Positions come in order along the axis, so a shared face is the last one added.
        if (n == 0 || position[a][n - 1] != x) {
          position[a][n] = x;
          term[a][n++] = axis_term(a, x);
        }
        return n - 1;
      };
      for (int i = 0; i < count; ++i) {
        std::int64_t first, inside;
        centres_inside(texel_u(a, lo[a][i]), texel_u(a, hi[a][i]), first, inside);
        // More candidates than a box takes, or more positions than the grid holds: bounds().
        if (inside + 2 > kMostCandidates || n + inside + 2 > kMostPositions) return each_box();
        candidates[a][i] = static_cast<int>(inside + 2);
        // bounds()'s candidates: lo, hi and the centres inside (none when inside is -1).
        candidate[a][i][0] = add(lo[a][i]);
        for (std::int64_t k = 0; k < inside; ++k) {
          candidate[a][i][2 + k] = add(centre(a, first + k));
        }
        if (inside >= 0) candidate[a][i][1] = add(hi[a][i]);
      }
      positions[a] = n;
      grid *= n;
    }
    constexpr int kMostValues = D == 2 ? 256 : 512;
    if (grid > kMostValues) return each_box();
    // The value at every point of the positions' grid, axis 0 fastest.
    double value[kMostValues];
    {
      int k[D] = {};
      for (int v = 0;; ++v) {
        const AxisTerm* terms[D];
        for (int a = 0; a < D; ++a) terms[a] = &term[a][k[a]];
        value[v] = interpolate(terms);
        int a = 0;
        while (a < D && ++k[a] == positions[a]) k[a++] = 0;
        if (a == D) break;
      }
    }
    int index[D] = {};
    for (int box = 0;; ++box) {
      double least = kNoPoint, most = -kNoPoint;
      std::int64_t points = 1;
      for (int a = 0; a < D; ++a) points *= candidates[a][index[a]];
      if (points <= kMostCandidates) {
        int k[D] = {};
        for (;;) {
          int v = 0;
          for (int a = D - 1; a >= 0; --a) v = v * positions[a] + candidate[a][index[a]][k[a]];
          least = std::min(least, value[v]);
          most = std::max(most, value[v]);
          int a = 0;
          while (a < D && ++k[a] == candidates[a][index[a]]) k[a++] = 0;
          if (a == D) break;
        }
      } else {
        double box_lo[D], box_hi[D];
        for (int a = 0; a < D; ++a) {
          box_lo[a] = lo[a][index[a]];
          box_hi[a] = hi[a][index[a]];
        }
        for_each_texel(box_lo, box_hi, [&](double v) {
          least = std::min(least, v);
          most = std::max(most, v);
        });
      }
      out[box] = radius_range(least, most);
      int a = 0;
      while (a < D && ++index[a] == count) index[a++] = 0;
      if (a == D) return;
    }
  }

  // The bounds of r over the box [lo, hi] (the parent) and the lower bound of r over each of its
  // 2^D halves (child c spans [lo, mid] on axis a where bit a of c is 0, [mid, hi] where it is
  // 1), into child_lower[c]: what bounds() gives for each box, up to a few ulp. The boxes'
  // candidate points lie on one grid per axis (lo, mid, hi and the parent's texel centres),
  // interpolated once, one axis at a time (bilinear_split() or trilinear_split() where the map
  // is multilinear on the parent, else texel_grid_split()), and each box takes its own from it.
  // Inlined into the engine's split: the common case without a call.
  __attribute__((always_inline)) std::pair<double, double> split_bounds(const double* lo,
                                                                        const double* mid,
                                                                        const double* hi,
                                                                        double* child_lower) const {
    std::pair<double, double> parent;
    if constexpr (D == 2) {
      if (bilinear_split(lo, mid, hi, child_lower, parent)) return parent;
    } else {
      if (trilinear_split(lo, mid, hi, child_lower, parent)) return parent;
    }
    return texel_grid_split(lo, mid, hi, child_lower);
  }

  // split_bounds() where some texel centre lies inside the parent (the written-out multilinear
  // case returned false): the map over the parent's run of texels, interpolate_runs(). In 3D a
  // parent with at most one centre inside on each axis (most of them) takes fixed_grid_extremes()
  // instead, the same doubles; fixed_sizes false takes the loops always (the tests compare them).
  // Never inlined: inlined into the engine's split_bounds() (2D) it kept that from being inlined
  // into its split(), 1 % more instructions at --ratio 2.
  __attribute__((noinline)) std::pair<double, double> texel_grid_split(
      const double* lo, const double* mid, const double* hi, double* child_lower,
      bool fixed_sizes = true) const;

  // split_bounds() where the map is multilinear on the parent (multilinear_on): the values at
  // the 3^D lattice of lo, mid and hi, one axis at a time (lattice_extremes), and each box's
  // extremes from them. Public so that the tests can compare bilinear_split() with it.
  std::pair<double, double> lattice_split(const double* lo, const double* mid, const double* hi,
                                          double* child_lower) const;

  // The bounds of r from the least and the most map value over a box.
  std::pair<double, double> radius_range(double least, double most) const {
    if (density_) return {to_radius(most), least > 0 ? to_radius(least) : radius_max_};
    return {to_radius(least), to_radius(most)};
  }

  // Whether no texel centre lies inside the box on any axis: the map is multilinear on it, and
  // its extremes over the box lie at the box's corners.
  bool multilinear_on(const double* lo, const double* hi) const {
    for (int a = 0; a < D; ++a) {
      const double u_lo = texel_u(a, lo[a]), u_hi = texel_u(a, hi[a]);
      // No integer in (u_lo, u_hi), hi on the next one allowed: floor(u_lo) + 1, by truncation
      // of a shifted value as axis_term takes it (the rounding of u + 1 then puts all of the
      // box's points between the same texels), and u_hi at most that. Faces fall on centres
      // whenever a cell is a whole number of texels, from a map's resolution commensurate with
      // the tile; the value there is the upper texel's, its weight 1.
      const auto next_centre = static_cast<std::int64_t>(u_lo + 1.0);
      if (static_cast<std::int64_t>(u_hi + 1.0) != next_centre &&
          u_hi != static_cast<double>(next_centre)) {
        return false;
      }
    }
    return true;
  }

  double lower_bound(const double* lo, const double* hi) const { return bounds(lo, hi).first; }

  // The interpolated map value at x (box coordinates), clamped into the range of the texels it
  // interpolates, so that it never leaves the range that bounds() takes.
  double value_at(const double* x) const {
    AxisTerm term[D];
    const AxisTerm* terms[D];
    for (int a = 0; a < D; ++a) {
      term[a] = axis_term(a, x[a]);
      terms[a] = &term[a];
    }
    return interpolate(terms);
  }

  // r from a map value (the density's largest value gives the smallest r).
  double to_radius(double value) const {
    if (density_) return value > 0 ? density_radius(D, radius_, radius_max_, value) : kNoPoint;
    return std::min(value, radius_max_);
  }

  // The relative point density (radius / r)^d of each texel's own value (0 where the density is
  // 0), averaged over the texels (mean) and over the points they would hold (the sum of its
  // squares over its sum): a count's first time limit (the engine's first_limit) needs no more.
  // The interpolation between texels is not taken into account.
  std::pair<double, double> density_means() const {
    double sum = 0, squares = 0;
    for (const float value : map_.values) {
      const double r = to_radius(value);
      if (r == kNoPoint) continue;
      const double w = std::pow(radius_ / r, D);
      sum += w;
      squares += w * w;
    }
    const double mean = sum / static_cast<double>(map_.values.size());
    return {mean, sum > 0 ? squares / sum : 0.0};
  }

 private:
  // Points a box's bounds evaluate the map at, at most, before they take the texels instead.
  static constexpr std::int64_t kMostCandidates = D == 2 ? 16 : 27;
  // Positions per axis of split_bounds' grid: lo, mid, hi and up to 9 (3D) or 13 (2D) texel
  // centres inside the parent. With more, a half holds more centres than a box that takes
  // candidates can (kMostCandidates), so the grid would serve few boxes: each box takes bounds().
  static constexpr int kGridSide = D == 2 ? 16 : 12;
  // Points of split_bounds' grid, at most: no more than its boxes' candidates together.
  static constexpr int kMostGridPoints = ((1 << D) + 1) * static_cast<int>(kMostCandidates);
  // The lattice of a split box's lo, mid and hi.
  static constexpr int kLatticePoints = D == 2 ? 9 : 27;

  // A split's results from each box's least and most map value (box b < 2^D child b, box 2^D
  // the parent): child_lower[b] = radius_range().first and the parent's radius_range(), with the 3D
  // density's cube roots taken together (two lanes at a time with SSE2: density_radius_2() gives
  // each lane the double of to_radius(), plain_cbrt_2() plain_cbrt_n()'s steps).
  std::pair<double, double> split_radii(const double* least, const double* most,
                                        double* child_lower) const {
    constexpr int kChildren = 1 << D;
    double value[kChildren + 2], r[kChildren + 2];
    for (int b = 0; b < kChildren; ++b) value[b] = density_ ? most[b] : least[b];
    value[kChildren] = density_ ? most[kChildren] : least[kChildren];
    value[kChildren + 1] = density_ ? least[kChildren] : most[kChildren];
    if (density_) {
      if constexpr (D == 3) {
#if defined(__SSE2__) && !defined(PDSGEN_NO_SIMD)
        for (int b = 0; b < kChildren + 2; b += 2) {
          _mm_storeu_pd(r + b, density_radius_2(_mm_loadu_pd(value + b)));
        }
#else
        double x[kChildren + 2], root[kChildren + 2];
        for (int b = 0; b < kChildren + 2; ++b) x[b] = value[b] > 0 ? value[b] : 1.0;
        plain_cbrt_n<kChildren + 2>(x, root);
        for (int b = 0; b < kChildren + 2; ++b) {
          r[b] = value[b] > 0 ? std::min(radius_ / root[b], radius_max_) : kNoPoint;
        }
#endif
      } else {
        // (Lanes took more instructions here than sqrt one value at a time.)
        for (int b = 0; b < kChildren + 2; ++b) r[b] = to_radius(value[b]);
      }
    } else {
      for (int b = 0; b < kChildren + 2; ++b) r[b] = to_radius(value[b]);
    }
    for (int b = 0; b < kChildren; ++b) child_lower[b] = r[b];
    if (density_ && !(least[kChildren] > 0)) r[kChildren + 1] = radius_max_;
    return {r[kChildren], r[kChildren + 1]};
  }

 public:
  // split_bounds() in 2D where the map is bilinear on the parent (multilinear_on(), else it
  // returns false): lattice_split()'s values, the same doubles. The same products, sums and
  // clamps for each lattice value, written out for 3 x 3 positions and 2 x 2 texels (with SSE2
  // two lanes at a time, each lane as the scalar step) rather than through loops over arrays: a
  // split calls it once, and with a map it was a large part of a split's cost. Three things are
  // taken otherwise, with the same values:
  // - lo's weight as mid's and hi's are (lattice_split takes axis_term's, which is 0 beyond the
  //   outermost centre of a bounded map; there both texels are the edge one, and a step's clamp
  //   gives that texel's value whatever the weights);
  // - the minima and maxima in other orders and pairs: every value is finite (a map holds no NaN
  //   or infinity, the weights lie in [0, 1]), and a zero's sign can only matter where
  //   to_radius() tests value > 0, which both zeros fail;
  // - the parent's lower bound of r as the least of its children's, the same double as
  //   to_radius() of the largest value: r falls with the density (equals a radius map's value,
  //   capped) and each step of to_radius() (sqrt, division, cap) is monotone.
  __attribute__((always_inline)) bool bilinear_split(const double* lo, const double* mid,
                                                     const double* hi, double* child_lower,
                                                     std::pair<double, double>& parent) const {
    static_assert(D == 2, "bilinear_split is the 2D case of lattice_split");
    // Per axis a: the texels that lo lies between and the weights at lo, mid and hi.
    double w0[2][3], w1[2][3];
    std::size_t offset[2][2];
    for (int a = 0; a < 2; ++a) {
      if (!split_axis(a, lo, mid, hi, offset[a], w0[a], w1[a])) return false;
    }
    const double t00 = map_.values[offset[0][0] + offset[1][0]];
    const double t10 = map_.values[offset[0][1] + offset[1][0]];
    const double t01 = map_.values[offset[0][0] + offset[1][1]];
    const double t11 = map_.values[offset[0][1] + offset[1][1]];
    double least[4], most[4];  // each child's (x bit r, y bit b: child r + 2 b)
#if defined(__SSE2__) && !defined(PDSGEN_NO_SIMD)
    // (1 - t) p + t q clamped into [min(p, q), max(p, q)], lane by lane.
    const auto lerp = [](__m128d v0, __m128d v1, __m128d p, __m128d q, __m128d low, __m128d high) {
      const __m128d v = _mm_add_pd(_mm_mul_pd(v0, p), _mm_mul_pd(v1, q));
      return _mm_min_pd(_mm_max_pd(v, low), high);
    };
    // Along x, both texel rows in the two lanes: row[i] = (y row 0, y row 1) at x position i.
    const __m128d p = _mm_set_pd(t01, t00), q = _mm_set_pd(t11, t10);
    const __m128d pq_low = _mm_min_pd(p, q), pq_high = _mm_max_pd(p, q);
    __m128d row[3];
    for (int i = 0; i < 3; ++i) {
      row[i] = lerp(_mm_set1_pd(w0[0][i]), _mm_set1_pd(w1[0][i]), p, q, pq_low, pq_high);
    }
    // Along y: x positions 0 and 1 in the two lanes for each y position j (lattice points
    // 3 j and 3 j + 1), and x position 2 at y positions 0 and 1, then 2 (points 2, 5; 8).
    const __m128d a = _mm_unpacklo_pd(row[0], row[1]), b = _mm_unpackhi_pd(row[0], row[1]);
    const __m128d ab_low = _mm_min_pd(a, b), ab_high = _mm_max_pd(a, b);
    __m128d left[3];
    for (int j = 0; j < 3; ++j) {
      left[j] = lerp(_mm_set1_pd(w0[1][j]), _mm_set1_pd(w1[1][j]), a, b, ab_low, ab_high);
    }
    const __m128d c = _mm_unpacklo_pd(row[2], row[2]), d = _mm_unpackhi_pd(row[2], row[2]);
    const __m128d cd_low = _mm_min_pd(c, d), cd_high = _mm_max_pd(c, d);
    const __m128d right01 = lerp(_mm_loadu_pd(w0[1]), _mm_loadu_pd(w1[1]), c, d, cd_low, cd_high);
    const __m128d right2 =
        lerp(_mm_set1_pd(w0[1][2]), _mm_set1_pd(w1[1][2]), c, d, cd_low, cd_high);
    // The x ranges of y position j: (points 3 j, 3 j + 1) and (3 j + 1, 3 j + 2) in two lanes.
    const __m128d shifted[3] = {_mm_shuffle_pd(left[0], right01, 1),
                                _mm_shuffle_pd(left[1], right01, 3),
                                _mm_shuffle_pd(left[2], right2, 1)};
    __m128d low[3], high[3];
    for (int j = 0; j < 3; ++j) {
      low[j] = _mm_min_pd(left[j], shifted[j]);
      high[j] = _mm_max_pd(left[j], shifted[j]);
    }
    // Children 0, 1 (y range 0) and 2, 3 (y range 1).
    _mm_storeu_pd(least, _mm_min_pd(low[0], low[1]));
    _mm_storeu_pd(least + 2, _mm_min_pd(low[1], low[2]));
    _mm_storeu_pd(most, _mm_max_pd(high[0], high[1]));
    _mm_storeu_pd(most + 2, _mm_max_pd(high[1], high[2]));
#else
    const auto lerp = [](double v0, double v1, double p, double q) {
      const double v = v0 * p + v1 * q;
      return std::min(std::max(v, std::min(p, q)), std::max(p, q));
    };
    double row0[3], row1[3];
    for (int i = 0; i < 3; ++i) {
      row0[i] = lerp(w0[0][i], w1[0][i], t00, t10);
      row1[i] = lerp(w0[0][i], w1[0][i], t01, t11);
    }
    double lattice[9];  // x position i, y position j at i + 3 j
    for (int j = 0; j < 3; ++j) {
      for (int i = 0; i < 3; ++i) lattice[i + 3 * j] = lerp(w0[1][j], w1[1][j], row0[i], row1[i]);
    }
    for (int b = 0; b < 2; ++b) {
      for (int r = 0; r < 2; ++r) {
        const double* l = lattice + r + 3 * b;
        least[r + 2 * b] = std::min(std::min(l[0], l[1]), std::min(l[3], l[4]));
        most[r + 2 * b] = std::max(std::max(l[0], l[1]), std::max(l[3], l[4]));
      }
    }
#endif
    const double parent_least =
        std::min(std::min(least[0], least[1]), std::min(least[2], least[3]));
    const double parent_most = std::max(std::max(most[0], most[1]), std::max(most[2], most[3]));
    // split_radii(): the children's lower bounds, then the parent's.
    if (density_) {
#if defined(__SSE2__) && !defined(PDSGEN_NO_SIMD)
      for (int k = 0; k < 4; k += 2) {
        _mm_storeu_pd(child_lower + k, density_radius_2(_mm_loadu_pd(most + k)));
      }
#else
      for (int k = 0; k < 4; ++k) child_lower[k] = to_radius(most[k]);
#endif
    } else {
      for (int k = 0; k < 4; ++k) child_lower[k] = to_radius(least[k]);
    }
    const double r_lo = std::min(std::min(child_lower[0], child_lower[1]),
                                 std::min(child_lower[2], child_lower[3]));
    const double r_hi = density_ ? (parent_least > 0 ? to_radius(parent_least) : radius_max_)
                                 : to_radius(parent_most);
    parent = {r_lo, r_hi};
    return true;
  }

  // split_bounds() in 3D where the map is trilinear on the parent (multilinear_on(), else it
  // returns false): lattice_split()'s values, the same doubles, written out as bilinear_split()
  // is in 2D (its comment says why the weights, the orders of the minima and maxima and the
  // parent's lower bound may be taken otherwise). Lanes, with SSE2: along x the two texel
  // slices along z at x position 2, and x positions 0 and 1 (one texel, two weights) for each
  // texel row; along y and z x positions 0 and 1 together, and apart from them x position 2's
  // values in pairs. The cube roots (3D density) are 9, not split_radii()'s 10: the parent's
  // lower bound is r of the child whose largest value is the parent's (the same double in, the
  // same root out; plain_cbrt_n() is not proven monotone, so not the least of the children's r).
  __attribute__((always_inline)) bool trilinear_split(const double* lo, const double* mid,
                                                      const double* hi, double* child_lower,
                                                      std::pair<double, double>& parent) const {
    static_assert(D == 3, "trilinear_split is the 3D case of lattice_split");
    // As bilinear_split(): per axis the texels that lo lies between and the weights.
    double w0[3][3], w1[3][3];
    std::size_t offset[3][2];
    for (int a = 0; a < 3; ++a) {
      if (!split_axis(a, lo, mid, hi, offset[a], w0[a], w1[a])) return false;
    }
    double t[2][2][2];  // texel (x, y, z), z fastest
    for (int x = 0; x < 2; ++x) {
      for (int y = 0; y < 2; ++y) {
        for (int z = 0; z < 2; ++z) {
          t[x][y][z] = map_.values[offset[0][x] + offset[1][y] + offset[2][z]];
        }
      }
    }
    double least[8], most[8];  // each child's (x, y, z bits r, s, b: child r + 2 s + 4 b)
#if defined(__SSE2__) && !defined(PDSGEN_NO_SIMD)
    // (1 - t) p + t q clamped into [min(p, q), max(p, q)], lane by lane.
    const auto lerp = [](__m128d v0, __m128d v1, __m128d p, __m128d q) {
      const __m128d v = _mm_add_pd(_mm_mul_pd(v0, p), _mm_mul_pd(v1, q));
      return _mm_min_pd(_mm_max_pd(v, _mm_min_pd(p, q)), _mm_max_pd(p, q));
    };
    const auto at = [](const double(*w)[3], int a, int k) { return _mm_set1_pd(w[a][k]); };
    // Along x: x01[y][z] = x positions (0, 1) of texel row (y, z); x2[y] = x position 2 of the
    // texel rows (y, z = 0) and (y, z = 1).
    const __m128d w0_x01 = _mm_loadu_pd(w0[0]), w1_x01 = _mm_loadu_pd(w1[0]);
    __m128d x01[2][2], x2[2];
    for (int y = 0; y < 2; ++y) {
      for (int z = 0; z < 2; ++z) {
        x01[y][z] = lerp(w0_x01, w1_x01, _mm_set1_pd(t[0][y][z]), _mm_set1_pd(t[1][y][z]));
      }
      x2[y] = lerp(at(w0, 0, 2), at(w1, 0, 2), _mm_loadu_pd(t[0][y]), _mm_loadu_pd(t[1][y]));
    }
    // Along y, at y position j: y01[j][z] (x positions 0, 1 of texel slice z), y2[j] (x position
    // 2, texel slices 0 and 1).
    __m128d y01[3][2], y2[3];
    for (int j = 0; j < 3; ++j) {
      for (int z = 0; z < 2; ++z) {
        y01[j][z] = lerp(at(w0, 1, j), at(w1, 1, j), x01[0][z], x01[1][z]);
      }
      y2[j] = lerp(at(w0, 1, j), at(w1, 1, j), x2[0], x2[1]);
    }
    // Along z, at z position k: left[j][k] = lattice points (0, j, k) and (1, j, k); right01[k]
    // = (2, 0, k) and (2, 1, k); right2 = (2, 2, 0) and (2, 2, 1), right22 (2, 2, 2) in both.
    __m128d left[3][3], right01[3];
    const __m128d p01 = _mm_unpacklo_pd(y2[0], y2[1]), q01 = _mm_unpackhi_pd(y2[0], y2[1]);
    for (int k = 0; k < 3; ++k) {
      for (int j = 0; j < 3; ++j) {
        left[j][k] = lerp(at(w0, 2, k), at(w1, 2, k), y01[j][0], y01[j][1]);
      }
      right01[k] = lerp(at(w0, 2, k), at(w1, 2, k), p01, q01);
    }
    const __m128d p2 = _mm_unpacklo_pd(y2[2], y2[2]), q2 = _mm_unpackhi_pd(y2[2], y2[2]);
    const __m128d right2 = lerp(_mm_loadu_pd(w0[2]), _mm_loadu_pd(w1[2]), p2, q2);
    const __m128d right22 = lerp(at(w0, 2, 2), at(w1, 2, 2), p2, q2);
    // The x ranges at (j, k): points (0, 1) and (1, 2) in two lanes, then the y ranges, then z.
    const __m128d shifted[3][3] = {
        {_mm_shuffle_pd(left[0][0], right01[0], 1), _mm_shuffle_pd(left[0][1], right01[1], 1),
         _mm_shuffle_pd(left[0][2], right01[2], 1)},
        {_mm_shuffle_pd(left[1][0], right01[0], 3), _mm_shuffle_pd(left[1][1], right01[1], 3),
         _mm_shuffle_pd(left[1][2], right01[2], 3)},
        {_mm_shuffle_pd(left[2][0], right2, 1), _mm_shuffle_pd(left[2][1], right2, 3),
         _mm_shuffle_pd(left[2][2], right22, 1)}};
    __m128d low[3][3], high[3][3];
    for (int j = 0; j < 3; ++j) {
      for (int k = 0; k < 3; ++k) {
        low[j][k] = _mm_min_pd(left[j][k], shifted[j][k]);
        high[j][k] = _mm_max_pd(left[j][k], shifted[j][k]);
      }
    }
    for (int s = 0; s < 2; ++s) {
      __m128d low_y[3], high_y[3];
      for (int k = 0; k < 3; ++k) {
        low_y[k] = _mm_min_pd(low[s][k], low[s + 1][k]);
        high_y[k] = _mm_max_pd(high[s][k], high[s + 1][k]);
      }
      for (int b = 0; b < 2; ++b) {
        _mm_storeu_pd(least + 2 * s + 4 * b, _mm_min_pd(low_y[b], low_y[b + 1]));
        _mm_storeu_pd(most + 2 * s + 4 * b, _mm_max_pd(high_y[b], high_y[b + 1]));
      }
    }
#else
    const auto lerp = [](double v0, double v1, double p, double q) {
      const double v = v0 * p + v1 * q;
      return std::min(std::max(v, std::min(p, q)), std::max(p, q));
    };
    double x[2][2][3], y[2][3][3], lattice[3][3][3];  // by texel or position, x fastest
    for (int z = 0; z < 2; ++z) {
      for (int s = 0; s < 2; ++s) {
        for (int i = 0; i < 3; ++i) x[z][s][i] = lerp(w0[0][i], w1[0][i], t[0][s][z], t[1][s][z]);
      }
      for (int j = 0; j < 3; ++j) {
        for (int i = 0; i < 3; ++i) y[z][j][i] = lerp(w0[1][j], w1[1][j], x[z][0][i], x[z][1][i]);
      }
    }
    for (int k = 0; k < 3; ++k) {
      for (int j = 0; j < 3; ++j) {
        for (int i = 0; i < 3; ++i) {
          lattice[k][j][i] = lerp(w0[2][k], w1[2][k], y[0][j][i], y[1][j][i]);
        }
      }
    }
    for (int c = 0; c < 8; ++c) {
      const int r = c & 1, s = (c >> 1) & 1, b = c >> 2;
      least[c] = kNoPoint;
      most[c] = -kNoPoint;
      for (int corner = 0; corner < 8; ++corner) {
        const double v = lattice[b + (corner >> 2)][s + ((corner >> 1) & 1)][r + (corner & 1)];
        least[c] = std::min(least[c], v);
        most[c] = std::max(most[c], v);
      }
    }
#endif
    double parent_least = least[0], parent_most = most[0];
    for (int c = 1; c < 8; ++c) {
      parent_least = std::min(parent_least, least[c]);
      parent_most = std::max(parent_most, most[c]);
    }
    // split_radii(): the children's lower bounds, then the parent's.
    if (density_) {
      const double x = parent_least > 0 ? parent_least : 1.0;
#if defined(__SSE2__) && !defined(PDSGEN_NO_SIMD)
      for (int c = 0; c < 8; c += 2) {
        _mm_storeu_pd(child_lower + c, density_radius_2(_mm_loadu_pd(most + c)));
      }
      const double root_least = _mm_cvtsd_f64(plain_cbrt_2(_mm_set1_pd(x)));
#else
      double value[9], root[9];
      for (int c = 0; c < 8; ++c) value[c] = most[c] > 0 ? most[c] : 1.0;
      value[8] = x;
      plain_cbrt_n<9>(value, root);
      for (int c = 0; c < 8; ++c) {
        child_lower[c] = most[c] > 0 ? std::min(radius_ / root[c], radius_max_) : kNoPoint;
      }
      const double root_least = root[8];
#endif
      double r_lo = child_lower[0];
      for (int c = 1; c < 8; ++c) r_lo = most[c] == parent_most ? child_lower[c] : r_lo;
      parent = {r_lo, parent_least > 0 ? std::min(radius_ / root_least, radius_max_) : radius_max_};
    } else {
      for (int c = 0; c < 8; ++c) child_lower[c] = to_radius(least[c]);
      parent = {to_radius(parent_least), to_radius(parent_most)};
    }
    return true;
  }

 private:
#if defined(__SSE2__) && !defined(PDSGEN_NO_SIMD)
  // to_radius() of two density values, lane by lane: radius / w^(1/D) (sqrt, or plain_cbrt's
  // steps in 3D) capped, +inf where w is 0.
  __attribute__((always_inline)) __m128d density_radius_2(__m128d w) const {
    const __m128d positive = _mm_cmpgt_pd(w, _mm_setzero_pd());
    const __m128d safe =
        _mm_or_pd(_mm_and_pd(positive, w), _mm_andnot_pd(positive, _mm_set1_pd(1.0)));
    __m128d root;
    if constexpr (D == 2) {
      root = _mm_sqrt_pd(safe);
    } else {
      root = plain_cbrt_2(safe);
    }
    const __m128d r = _mm_min_pd(_mm_div_pd(_mm_set1_pd(radius_), root), _mm_set1_pd(radius_max_));
    return _mm_or_pd(_mm_and_pd(positive, r), _mm_andnot_pd(positive, _mm_set1_pd(kNoPoint)));
  }
#endif

  // Axis a of bilinear_split() and trilinear_split(): false where a texel centre lies inside
  // (lo, hi) (multilinear_on()'s test, on the same doubles); else the two texels that lo lies
  // between (axis_term()'s offsets) and their weights w0[k], w1[k] at lo, mid and hi (k = 0, 1,
  // 2).
  __attribute__((always_inline)) bool split_axis(int a, const double* lo, const double* mid,
                                                 const double* hi, std::size_t* offset, double* w0,
                                                 double* w1) const {
    const double u[3] = {texel_u(a, lo[a]), texel_u(a, mid[a]), texel_u(a, hi[a])};
    const auto next_centre = static_cast<std::int64_t>(u[0] + 1.0);
    if (static_cast<std::int64_t>(u[2] + 1.0) != next_centre &&
        u[2] != static_cast<double>(next_centre)) {
      return false;
    }
    std::int64_t i = next_centre - 1, j = next_centre;
    if (periodic_) {
      if (i < 0) i += n_[a];
      if (j >= n_[a]) j -= n_[a];
    } else if (i < 0 || j >= n_[a]) {
      i = j = i < 0 ? 0 : n_[a] - 1;
    }
    offset[0] =
        static_cast<std::size_t>(std::min(std::max(i, std::int64_t{0}), n_[a] - 1)) * stride_[a];
    offset[1] =
        static_cast<std::size_t>(std::min(std::max(j, std::int64_t{0}), n_[a] - 1)) * stride_[a];
    const auto floor_lo = static_cast<double>(next_centre - 1);
    for (int k = 0; k < 3; ++k) {
      const double f = std::min(std::max(u[k] - floor_lo, 0.0), 1.0);
      w0[k] = 1.0 - f;
      w1[k] = f;
    }
    return true;
  }

  // value_at's work on one axis at coordinate x: the offsets of the two texels it interpolates
  // between and their weights (1 - t, t). Points on a grid share it along each axis.
  struct AxisTerm {
    std::size_t offset[2];
    double weight[2];
  };
  // Inlined: out of line it cost a 2D run with a map 2 % more instructions (callgrind).
  __attribute__((always_inline)) AxisTerm axis_term(int a, double x) const {
    const double u = texel_u(a, x);
    // u >= -0.5 up to rounding, so the truncation of u + 1 is floor(u) + 1.
    std::int64_t i = static_cast<std::int64_t>(u + 1.0) - 1;
    double t = u - static_cast<double>(i);
    std::int64_t j = i + 1;
    if (periodic_) {
      if (i < 0) i += n_[a];
      if (j >= n_[a]) j -= n_[a];
    } else if (i < 0 || j >= n_[a]) {
      // Beyond the outermost texel centres: that texel's value.
      i = j = i < 0 ? 0 : n_[a] - 1;
      t = 0;
    }
    const auto offset = [&](std::int64_t k) {
      return static_cast<std::size_t>(std::min(std::max(k, std::int64_t{0}), n_[a] - 1)) *
             stride_[a];
    };
    const double f = std::min(std::max(t, 0.0), 1.0);
    return {{offset(i), offset(j)}, {1.0 - f, f}};
  }
  // The value from each axis' term (terms[a] for axis a): for each corner in order, the weights
  // multiplied over the axes in order, and the sum over the corners in order.
  double interpolate(const AxisTerm* const* terms) const {
    double value = 0, smallest = kNoPoint, largest = -kNoPoint;
    for (int corner = 0; corner < (1 << D); ++corner) {
      double weight = terms[0]->weight[corner & 1];
      std::size_t index = terms[0]->offset[corner & 1];
      for (int a = 1; a < D; ++a) {
        const int up = (corner >> a) & 1;
        weight *= terms[a]->weight[up];
        index += terms[a]->offset[up];
      }
      const double v = map_.values[index];
      value += weight * v;
      smallest = std::min(smallest, v);
      largest = std::max(largest, v);
    }
    return std::min(std::max(value, smallest), largest);
  }
  // For a box on which the map is multilinear between the same 2^D texels (term[a][0..2]: lo,
  // mid and hi on axis a), the least and most value over each of its 2^D halves (child c as in
  // split_bounds), from the values at the 3^D lattice of lo, mid and hi. The lattice is
  // interpolated one axis at a time: the texels along axis 0 at its three positions, those
  // results along axis 1, and so on, 3 + 9 (+ 27) steps instead of 9 (27) sums of 2^D products.
  // A step takes (1 - t) p + t q clamped into [min(p, q), max(p, q)], so a value stays within
  // the range of its texels (exactly their value where they are equal, 0 where they are 0) and
  // differs from value_at's by rounding only, a few ulp (tests/test_sampler_spacing.cpp bounds
  // it), far below the covers' margin. Then each child's extremes over its corners, one axis at
  // a time.
  void lattice_extremes(const AxisTerm (*term)[3], double* least, double* most) const {
    constexpr int kCorners = 1 << D;
    double texel[kCorners];
    for (int c = 0; c < kCorners; ++c) {
      std::size_t index = 0;
      for (int a = 0; a < D; ++a) index += term[a][0].offset[(c >> a) & 1];
      texel[c] = map_.values[index];
    }
    double lattice[kLatticePoints], step[kLatticePoints];
    if constexpr (D == 2) {
      lattice_step<0>(term, texel, step);
      lattice_step<1>(term, step, lattice);
    } else {
      lattice_step<0>(term, texel, lattice);
      lattice_step<1>(term, lattice, step);
      lattice_step<2>(term, step, lattice);
    }
    double low[kLatticePoints], high[kLatticePoints], low2[kLatticePoints], high2[kLatticePoints];
    if constexpr (D == 2) {
      extremes_step<0>(lattice, lattice, low, high);
      extremes_step<1>(low, high, least, most);
    } else {
      extremes_step<0>(lattice, lattice, low, high);
      extremes_step<1>(low, high, low2, high2);
      extremes_step<2>(low2, high2, least, most);
    }
  }
  // Step A of the interpolation: in[] has the axes below A by position (3 each) and the others
  // by texel (2), axis 0 fastest; out[] has axis A by position too.
  template <int A>
  static void lattice_step(const AxisTerm (*term)[3], const double* in, double* out) {
    constexpr int kInner = A == 0 ? 1 : A == 1 ? 3 : 9;
    constexpr int kOuter = (1 << D) >> (A + 1);
    for (int o = 0; o < kOuter; ++o) {
      for (int i = 0; i < 3; ++i) {
        const double w0 = term[A][i].weight[0], w1 = term[A][i].weight[1];
        for (int j = 0; j < kInner; ++j) {
          const double p = in[j + kInner * (2 * o)], q = in[j + kInner * (2 * o + 1)];
          const double v = w0 * p + w1 * q;
          out[j + kInner * (i + 3 * o)] = std::min(std::max(v, std::min(p, q)), std::max(p, q));
        }
      }
    }
  }
  // Step A of the extremes: the axes below A by range (2 each: [lo, mid], [mid, hi]) and the
  // others by lattice position (3), axis 0 fastest; out has axis A by range too.
  template <int A>
  static void extremes_step(const double* in_low, const double* in_high, double* out_low,
                            double* out_high) {
    constexpr int kRanges = 1 << A;
    constexpr int kRest = D - A == 1 ? 1 : D - A == 2 ? 3 : 9;
    for (int o = 0; o < kRest; ++o) {
      for (int bit = 0; bit < 2; ++bit) {
        for (int r = 0; r < kRanges; ++r) {
          const int from = r + kRanges * (bit + 3 * o), to = r + kRanges * (bit + 2 * o);
          out_low[to] = std::min(in_low[from], in_low[from + kRanges]);
          out_high[to] = std::max(in_high[from], in_high[from + kRanges]);
        }
      }
    }
  }

  // The offset into the map of texel k on axis a (k from -1 to n): wrapped where periodic, else
  // the edge texel beyond the edge, as axis_term takes them.
  std::size_t texel_offset(int a, std::int64_t k) const {
    if (periodic_) {
      if (k < 0) k += n_[a];
      if (k >= n_[a]) k -= n_[a];
    }
    return static_cast<std::size_t>(std::min(std::max(k, std::int64_t{0}), n_[a] - 1)) * stride_[a];
  }

  // split_bounds' grid of positions (count[a] on axis a; position i between the texels pick[a][i]
  // and pick[a][i] + 1 of the axis' run of texels[a], at weight[a][i] from the lower) into
  // value[] (axis 0 fastest), one axis at a time as lattice_extremes does.
  void interpolate_runs(const int* count, const int* texels, const int (*pick)[kGridSide],
                        const double (*weight)[kGridSide], const std::size_t (*run)[kGridSide],
                        double* value) const {
    double buffer[2][kMostGridPoints];
    // The parent's texels, axis 0 fastest; then axis a replaces its texels by its positions.
    int block = 1;
    for (int a = 0; a < D; ++a) block *= texels[a];
    double* in = buffer[0];
    if constexpr (D == 2) {
      for (int k1 = 0; k1 < texels[1]; ++k1) {
        for (int k0 = 0; k0 < texels[0]; ++k0) {
          in[k0 + texels[0] * k1] = map_.values[run[0][k0] + run[1][k1]];
        }
      }
    } else {
      for (int k2 = 0; k2 < texels[2]; ++k2) {
        for (int k1 = 0; k1 < texels[1]; ++k1) {
          const std::size_t base = run[1][k1] + run[2][k2];
          for (int k0 = 0; k0 < texels[0]; ++k0) {
            in[k0 + texels[0] * (k1 + texels[1] * k2)] = map_.values[base + run[0][k0]];
          }
        }
      }
    }
    int inner = 1, outer = block / texels[0];
    for (int a = 0; a < D; ++a) {
      double* out = a == D - 1 ? value : buffer[(a + 1) & 1];
      for (int o = 0; o < outer; ++o) {
        for (int i = 0; i < count[a]; ++i) {
          const double w1 = weight[a][i], w0 = 1.0 - w1;
          const double* low = in + inner * (pick[a][i] + texels[a] * o);
          const double* high = low + inner;
          double* to = out + inner * (i + count[a] * o);
          for (int j = 0; j < inner; ++j) {
            const double p = low[j], q = high[j];
            to[j] = std::min(std::max(w0 * p + w1 * q, std::min(p, q)), std::max(p, q));
          }
        }
      }
      in = out;
      inner *= count[a];
      if (a + 1 < D) outer /= texels[a + 1];
    }
  }

  // interpolate_runs() and run_extremes() in 3D for a grid of P<a> positions and T<a> texels on
  // axis a (3 and 2 where no centre lies inside the parent, 3 and 3 where one lies at mid, 4 and
  // 3 where one lies inside a half), sizes known when compiled so that the loops unroll. Each
  // grid value is the same double as interpolate_runs()' (the same lerp of the same operands:
  // grid_step()); each box's least and most are taken over the same grid values in another
  // order, which gives the same values (bilinear_split's comment says why). With SSE2 two x
  // positions at a time, (0, 1) and (2, 3): a grid of 3 on x takes its last position twice (the
  // same double), which changes no box's extremes (it lies in the same ranges).
  template <int P0, int P1, int P2, int T0, int T1, int T2>
  void fixed_grid_extremes(const int* middle, const int (*pick)[kGridSide],
                           const double (*weight)[kGridSide], const std::size_t (*run)[kGridSide],
                           double* least, double* most) const {
    static_assert(D == 3, "the 3D grid");
    double texel[T0 * T1 * T2];
    for (int k2 = 0; k2 < T2; ++k2) {
      for (int k1 = 0; k1 < T1; ++k1) {
        const std::size_t base = run[1][k1] + run[2][k2];
        for (int k0 = 0; k0 < T0; ++k0) {
          texel[k0 + T0 * (k1 + T1 * k2)] = map_.values[base + run[0][k0]];
        }
      }
    }
#if defined(__SSE2__) && !defined(PDSGEN_NO_SIMD)
    using E = __m128d;
    constexpr int kX = 2;  // x positions as lanes of two
    int pick0[4];
    double weight0[4];
    for (int i = 0; i < 4; ++i) {
      pick0[i] = pick[0][std::min(i, P0 - 1)];
      weight0[i] = weight[0][std::min(i, P0 - 1)];
    }
    E step0[kX * T1 * T2];  // texel row o's x positions (2 h, 2 h + 1) at h + 2 o
    for (int h = 0; h < kX; ++h) {
      const E w1 = _mm_loadu_pd(weight0 + 2 * h), w0 = _mm_sub_pd(_mm_set1_pd(1.0), w1);
      const int i0 = pick0[2 * h], i1 = pick0[2 * h + 1];
      for (int o = 0; o < T1 * T2; ++o) {
        const double* row = texel + T0 * o;
        step0[h + kX * o] =
            lerp(w0, w1, _mm_set_pd(row[i1], row[i0]), _mm_set_pd(row[i1 + 1], row[i0 + 1]));
      }
    }
#else
    using E = double;
    constexpr int kX = P0;
    E step0[kX * T1 * T2];
    grid_step<1, P0, T0, T1 * T2>(texel, pick[0], weight[0], step0);
#endif
    constexpr int kRow = kX * P1;
    E step1[kRow * T2], value[kRow * P2];
    grid_step<kX, P1, T1, T2>(step0, pick[1], weight[1], step1);
    grid_step<kRow, P2, T2, 1>(step1, pick[2], weight[2], value);
    // Along z, y, then x, as run_extremes(): the children's halves (0: positions up to middle,
    // 1: from it) from the halves of the axes before, and the parent's whole range from its.
    E low2[3][kRow], high2[3][kRow];
    halves<P2, kRow>(value, value, middle[2], low2[0], high2[0], low2[1], high2[1]);
    whole<P2, kRow>(value, value, low2[2], high2[2]);
    E low1[5][kX], high1[5][kX];
    for (int r2 = 0; r2 < 2; ++r2) {
      halves<P1, kX>(low2[r2], high2[r2], middle[1], low1[2 * r2], high1[2 * r2], low1[2 * r2 + 1],
                     high1[2 * r2 + 1]);
    }
    whole<P1, kX>(low2[2], high2[2], low1[4], high1[4]);
#if defined(__SSE2__) && !defined(PDSGEN_NO_SIMD)
    // x positions 0..3 of each range of y and z: the halves split at middle (1 or 2).
    const int m = middle[0];
    for (int r = 0; r < 5; ++r) {
      double l[4], u[4];
      _mm_storeu_pd(l, low1[r][0]);
      _mm_storeu_pd(l + 2, low1[r][1]);
      _mm_storeu_pd(u, high1[r][0]);
      _mm_storeu_pd(u + 2, high1[r][1]);
      if (r == 4) {
        least[8] = std::min(std::min(l[0], l[1]), std::min(l[2], l[3]));
        most[8] = std::max(std::max(u[0], u[1]), std::max(u[2], u[3]));
        break;
      }
      least[2 * r] = m == 2 ? std::min(std::min(l[0], l[1]), l[2]) : std::min(l[0], l[1]);
      most[2 * r] = m == 2 ? std::max(std::max(u[0], u[1]), u[2]) : std::max(u[0], u[1]);
      least[2 * r + 1] = m == 1 ? std::min(std::min(l[2], l[3]), l[1]) : std::min(l[2], l[3]);
      most[2 * r + 1] = m == 1 ? std::max(std::max(u[2], u[3]), u[1]) : std::max(u[2], u[3]);
    }
#else
    for (int r = 0; r < 4; ++r) {
      halves<P0, 1>(low1[r], high1[r], middle[0], least + 2 * r, most + 2 * r, least + 2 * r + 1,
                    most + 2 * r + 1);
    }
    whole<P0, 1>(low1[4], high1[4], least + 8, most + 8);
#endif
  }
  // The steps of fixed_grid_extremes() on doubles or, with SSE2, on lanes of two (each lane the
  // double's step): (1 - t) p + t q clamped into [min(p, q), max(p, q)], as interpolate_runs().
  static double lane_min(double a, double b) {
    return std::min(a, b);
  }
  static double lane_max(double a, double b) {
    return std::max(a, b);
  }
  static double lerp(double w0, double w1, double p, double q) {
    return std::min(std::max(w0 * p + w1 * q, std::min(p, q)), std::max(p, q));
  }
  static double lerp_at(double w1, double p, double q) {
    return lerp(1.0 - w1, w1, p, q);
  }
#if defined(__SSE2__) && !defined(PDSGEN_NO_SIMD)
  static __m128d lane_min(__m128d a, __m128d b) {
    return _mm_min_pd(a, b);
  }
  static __m128d lane_max(__m128d a, __m128d b) {
    return _mm_max_pd(a, b);
  }
  static __m128d lerp(__m128d w0, __m128d w1, __m128d p, __m128d q) {
    const __m128d v = _mm_add_pd(_mm_mul_pd(w0, p), _mm_mul_pd(w1, q));
    return _mm_min_pd(_mm_max_pd(v, _mm_min_pd(p, q)), _mm_max_pd(p, q));
  }
  static __m128d lerp_at(double w1, __m128d p, __m128d q) {
    return lerp(_mm_set1_pd(1.0 - w1), _mm_set1_pd(w1), p, q);
  }
#endif
  // One axis of interpolate_runs(), its sizes known when compiled: the same lerp of the same
  // operands.
  template <int Inner, int Count, int Texels, int Outer, typename E>
  static void grid_step(const E* in, const int* pick, const double* weight, E* out) {
    for (int o = 0; o < Outer; ++o) {
      for (int i = 0; i < Count; ++i) {
        const E* low = in + Inner * (pick[i] + Texels * o);
        const E* high = low + Inner;
        E* to = out + Inner * (i + Count * o);
        for (int j = 0; j < Inner; ++j) to[j] = lerp_at(weight[i], low[j], high[j]);
      }
    }
  }
  // The least and most over positions 0..middle (into low0, high0) and middle..P-1 (low1, high1)
  // of P arrays of Inner values (position k at in + k Inner): prefix and suffix extremes, then
  // the one at middle (1 <= middle <= P - 2).
  template <int P, int Inner, typename E>
  static void halves(const E* in_low, const E* in_high, int middle, E* low0, E* high0, E* low1,
                     E* high1) {
    E prefix_low[P][Inner], prefix_high[P][Inner], suffix_low[P][Inner], suffix_high[P][Inner];
    for (int j = 0; j < Inner; ++j) {
      prefix_low[0][j] = in_low[j];
      prefix_high[0][j] = in_high[j];
      suffix_low[P - 1][j] = in_low[(P - 1) * Inner + j];
      suffix_high[P - 1][j] = in_high[(P - 1) * Inner + j];
    }
    for (int k = 1; k < P - 1; ++k) {
      for (int j = 0; j < Inner; ++j) {
        prefix_low[k][j] = lane_min(prefix_low[k - 1][j], in_low[k * Inner + j]);
        prefix_high[k][j] = lane_max(prefix_high[k - 1][j], in_high[k * Inner + j]);
      }
    }
    for (int k = P - 2; k >= 1; --k) {
      for (int j = 0; j < Inner; ++j) {
        suffix_low[k][j] = lane_min(suffix_low[k + 1][j], in_low[k * Inner + j]);
        suffix_high[k][j] = lane_max(suffix_high[k + 1][j], in_high[k * Inner + j]);
      }
    }
    for (int j = 0; j < Inner; ++j) {
      low0[j] = prefix_low[middle][j];
      high0[j] = prefix_high[middle][j];
      low1[j] = suffix_low[middle][j];
      high1[j] = suffix_high[middle][j];
    }
  }
  // The least and most over all P positions, as halves().
  template <int P, int Inner, typename E>
  static void whole(const E* in_low, const E* in_high, E* low, E* high) {
    for (int j = 0; j < Inner; ++j) {
      low[j] = in_low[j];
      high[j] = in_high[j];
    }
    for (int k = 1; k < P; ++k) {
      for (int j = 0; j < Inner; ++j) {
        low[j] = lane_min(low[j], in_low[k * Inner + j]);
        high[j] = lane_max(high[j], in_high[k * Inner + j]);
      }
    }
  }

  // The least and most of value[] (split_bounds' grid, axis 0 fastest) over each box: child b
  // takes on axis a the positions up to middle[a] (bit a of b is 0) or from it (1), the parent
  // (box 2^D) all of them. One axis at a time from the slowest: after axis a, an array per
  // combination of the ranges of axes a..D-1 (a child's bits, then the parent's).
  static void run_extremes(const int* count, const int* middle, const double* value, double* least,
                           double* most) {
    double low[2][kMostGridPoints], high[2][kMostGridPoints];
    const double* in_low = value;
    const double* in_high = value;
    int rest = 1;
    for (int a = 0; a < D; ++a) rest *= count[a];
    for (int a = D - 1; a >= 0; --a) {
      rest /= count[a];
      const int done = D - a, combos = (1 << done) + 1;
      double* out_low = a == 0 ? least : low[a & 1];
      double* out_high = a == 0 ? most : high[a & 1];
      for (int c = 0; c < combos; ++c) {
        const bool parent = c == combos - 1;
        // The source combination (of axes a+1..D-1) and this axis' run of positions.
        const int source = a == D - 1 ? 0 : parent ? (1 << (done - 1)) : c >> 1;
        const int from = parent || (c & 1) == 0 ? 0 : middle[a];
        const int to = parent || (c & 1) == 1 ? count[a] : middle[a] + 1;
        const double* s_low = in_low + source * rest * count[a];
        const double* s_high = in_high + source * rest * count[a];
        double* o_low = out_low + c * rest;
        double* o_high = out_high + c * rest;
        for (int j = 0; j < rest; ++j) {
          o_low[j] = s_low[from * rest + j];
          o_high[j] = s_high[from * rest + j];
        }
        for (int k = from + 1; k < to; ++k) {
          for (int j = 0; j < rest; ++j) {
            o_low[j] = std::min(o_low[j], s_low[k * rest + j]);
            o_high[j] = std::max(o_high[j], s_high[k * rest + j]);
          }
        }
      }
      in_low = out_low;
      in_high = out_high;
    }
  }

  // x (box coordinate on axis a) in texel units, less one half: texel centres at the integers.
  // By a product rather than a division, which the interpolation at every dart waits for; every
  // use takes this same double, so the boxes and the points agree on which texels they lie
  // between.
  double texel_u(int a, double x) const {
    return x * inverse_texel_[a] - 0.5;
  }

  // The texel centres strictly inside (u_lo, u_hi) (texel units less one half), as a
  // first index and a count (the count is -1 where u_lo == u_hi is a centre: bounds() then
  // takes lo alone on that axis).
  static void centres_inside(double u_lo, double u_hi, std::int64_t& first, std::int64_t& inside) {
    first = static_cast<std::int64_t>(u_lo + 2.0) - 1;  // floor(u_lo) + 1
    inside = std::max<std::int64_t>(0, static_cast<std::int64_t>(u_hi + 2.0) - 1 - first);
    if (static_cast<double>(first + inside - 1) >= u_hi) --inside;  // u_hi a centre
  }
  double centre(int a, std::int64_t index) const {
    return (static_cast<double>(index) + 0.5) * texel_[a];
  }

  // Calls visit(value) for every texel whose support (the open interval within one texel
  // width of its centre, wrapped or clamped to the edge texels) can meet [lo, hi], and a few
  // more: the range is widened by 1e-9 texel against rounding, which only weakens the bound.
  template <typename Visit>
  void for_each_texel(const double* lo, const double* hi, Visit&& visit) const {
    std::int64_t first[D], count[D];
    for (int a = 0; a < D; ++a) {
      const double u_lo = texel_u(a, lo[a]) - 1e-9;
      const double u_hi = texel_u(a, hi[a]) + 1e-9;
      // Floor by truncation of a shifted value (box coordinates are >= 0 up to rounding).
      const std::int64_t i = static_cast<std::int64_t>(u_lo + 2.0) - 2;
      const std::int64_t j = static_cast<std::int64_t>(u_hi + 2.0) - 1;
      if (periodic_) {
        first[a] = i;
        count[a] = std::min(j - i + 1, n_[a]);
      } else {
        first[a] = std::min(std::max(i, std::int64_t{0}), n_[a] - 1);
        count[a] = std::min(std::max(j, std::int64_t{0}), n_[a] - 1) - first[a] + 1;
      }
    }
    std::int64_t k[D] = {};
    for (;;) {
      std::size_t index = 0;
      for (int a = 0; a < D; ++a) {
        std::int64_t t = first[a] + k[a];
        if (periodic_) t = ((t % n_[a]) + n_[a]) % n_[a];
        index += static_cast<std::size_t>(t) * stride_[a];
      }
      visit(static_cast<double>(map_.values[index]));
      int a = 0;
      while (a < D && ++k[a] == count[a]) k[a++] = 0;
      if (a == D) return;
    }
  }

  const SpacingMap& map_;
  const double radius_;
  const double radius_max_;
  const bool density_;
  const bool periodic_;
  std::int64_t n_[D] = {};
  double texel_[D] = {};
  double inverse_texel_[D] = {};
  std::size_t stride_[D] = {};
};

template <int D>
inline std::pair<double, double> SpacingField<D>::lattice_split(const double* lo, const double* mid,
                                                                const double* hi,
                                                                double* child_lower) const {
  constexpr int kChildren = 1 << D;
  // The map is multilinear on the parent between the same 2^D texels, so each child's
  // extremes lie at its 2^D corners, points of the 3^D lattice of lo, mid and hi, and the
  // parent's are the children's together.
  AxisTerm term[D][3];
  for (int a = 0; a < D; ++a) {
    term[a][0] = axis_term(a, lo[a]);
    // mid and hi lie between the same texels, so only their weights differ (beyond the
    // outermost centre the two texels are one, and the weights do not matter); u's floor is
    // axis_term's, by truncation.
    const auto floor_lo =
        static_cast<double>(static_cast<std::int64_t>(texel_u(a, lo[a]) + 1.0) - 1);
    for (int k = 1; k < 3; ++k) {
      const double x = k == 1 ? mid[a] : hi[a];
      const double f = std::min(std::max(texel_u(a, x) - floor_lo, 0.0), 1.0);
      term[a][k] = {{term[a][0].offset[0], term[a][0].offset[1]}, {1.0 - f, f}};
#ifndef NDEBUG
      const AxisTerm alone = axis_term(a, x);
      if (texel_u(a, x) == floor_lo + 1) {
        // hi on the next centre: value_at takes that texel alone, as weight 1 does here.
        assert(alone.offset[0] == term[a][0].offset[1] && alone.weight[1] == 0);
      } else {
        assert(alone.offset[0] == term[a][0].offset[0] && alone.offset[1] == term[a][0].offset[1]);
        assert(alone.offset[0] == alone.offset[1] || alone.weight[1] == f);
      }
#endif
    }
  }
  double least[kChildren + 1], most[kChildren + 1];
  lattice_extremes(term, least, most);
  least[kChildren] = kNoPoint;
  most[kChildren] = -kNoPoint;
  for (int b = 0; b < kChildren; ++b) {
    least[kChildren] = std::min(least[kChildren], least[b]);
    most[kChildren] = std::max(most[kChildren], most[b]);
  }
  return split_radii(least, most, child_lower);
}

template <int D>
std::pair<double, double> SpacingField<D>::texel_grid_split(const double* lo, const double* mid,
                                                            const double* hi, double* child_lower,
                                                            bool fixed_sizes) const {
  constexpr int kChildren = 1 << D;
  // On each axis a box spans one of three ranges: 0 [lo, mid], 1 [mid, hi], 2 [lo, hi]. Box
  // b < kChildren is child b (range (b >> a) & 1 on axis a), box kChildren the parent (range 2).
  const auto box = [&](int b, double* box_lo, double* box_hi) {
    for (int a = 0; a < D; ++a) {
      const int r = b == kChildren ? 2 : (b >> a) & 1;
      box_lo[a] = r == 1 ? mid[a] : lo[a];
      box_hi[a] = r == 0 ? mid[a] : hi[a];
    }
  };
  // Where the grid would be too large (a parent across many texels): bounds() of each box.
  const auto each = [&] {
    for (int b = 0; b < kChildren; ++b) {
      double box_lo[D], box_hi[D];
      box(b, box_lo, box_hi);
      child_lower[b] = bounds(box_lo, box_hi).first;
    }
    return bounds(lo, hi);
  };
  // Some texel centre lies inside the parent. Per axis, the grid's positions in order: lo, the
  // centres inside (lo, mid), mid, the centres inside (mid, hi), hi (a centre at mid is mid
  // itself), so that on each axis a child's candidates are a run of them: from lo to mid, or
  // from mid to hi. Each position interpolates between texels floor(u) and floor(u) + 1 of the
  // parent's run of texels, from floor(u_lo) to floor(u_hi) + 1 (no more than the positions).
  int count[D], middle[D], texels[D];
  int pick[D][kGridSide];  // a position's lower texel, in the run
  double weight[D][kGridSide];
  std::size_t run[D][kGridSide];  // the run's texels, as offsets into the map
  std::int64_t candidates[3][D];  // bounds()'s per range (child's halves, parent) and axis
  for (int a = 0; a < D; ++a) {
    const double u[3] = {texel_u(a, lo[a]), texel_u(a, mid[a]), texel_u(a, hi[a])};
    std::int64_t first[3], inside[3];
    centres_inside(u[0], u[1], first[0], inside[0]);
    centres_inside(u[1], u[2], first[1], inside[1]);
    centres_inside(u[0], u[2], first[2], inside[2]);
    if (inside[2] > kGridSide - 3 || inside[0] < 0 || inside[1] < 0) return each();
    for (int r = 0; r < 3; ++r) candidates[r][a] = inside[r] + 2;
    // floor(u) by truncation, as axis_term.
    const std::int64_t floor_lo = static_cast<std::int64_t>(u[0] + 1.0) - 1;
    int n = 0;
    const auto add = [&](double position) {
      std::int64_t i = static_cast<std::int64_t>(position + 1.0) - 1;
      // Beyond the outermost centre of a bounded map both texels are the edge one, and the
      // weight does not matter.
      double f = std::min(std::max(position - static_cast<double>(i), 0.0), 1.0);
      // A point on a centre past lo is the upper end of the pair below (its value exactly
      // either way), so that the run ends at hi's centre when hi is one.
      if (f == 0 && i > floor_lo) {
        --i;
        f = 1;
      }
      pick[a][n] = static_cast<int>(i - floor_lo);
      weight[a][n++] = f;
    };
    add(u[0]);
    for (std::int64_t j = 0; j < inside[0]; ++j) add(static_cast<double>(first[0] + j));
    middle[a] = n;
    add(u[1]);
    for (std::int64_t j = 0; j < inside[1]; ++j) add(static_cast<double>(first[1] + j));
    add(u[2]);
    count[a] = n;
    texels[a] = pick[a][n - 1] + 2;
    // (Where centres_inside's rounding of u + 2 and axis_term's of u + 1 part, a run may exceed
    // the positions.)
    if (texels[a] > n) return each();
    for (int k = 0; k < texels[a]; ++k) run[a][k] = texel_offset(a, floor_lo + k);
  }
  // Which boxes take candidates (the others take texels, as in bounds()).
  bool takes[kChildren + 1];
  std::int64_t total = 0, grid_points = 1;
  for (int a = 0; a < D; ++a) grid_points *= count[a];
  for (int b = 0; b <= kChildren; ++b) {
    std::int64_t n = 1;
    for (int a = 0; a < D; ++a) n *= candidates[b == kChildren ? 2 : (b >> a) & 1][a];
    takes[b] = n <= kMostCandidates;
    if (takes[b]) total += n;
  }
  // A grid with many points no box takes (boxes taking different centres) costs more than the
  // boxes' own candidates.
  if (grid_points > total) return each();
  double least[kChildren + 1], most[kChildren + 1];
  if constexpr (D == 3) {
    // At most one centre inside the parent on each axis: every box takes candidates (no more
    // than 3^3 = kMostCandidates), and the grid's sizes are one of three per axis.
    const auto shape = [&](int a) {
      return count[a] == 3 && texels[a] == 2   ? 0
             : count[a] == 3 && texels[a] == 3 ? 1
             : count[a] == 4 && texels[a] == 3 ? 2
                                               : 3;
    };
    const int shapes = shape(0) + 4 * shape(1) + 16 * shape(2);
    const auto fixed = [&](auto sizes) {
      using S = decltype(sizes);
      fixed_grid_extremes<S::p0, S::p1, S::p2, S::t0, S::t1, S::t2>(middle, pick, weight, run,
                                                                    least, most);
      return split_radii(least, most, child_lower);
    };
    bool all_take = true;
    for (int b = 0; b <= kChildren; ++b) all_take = all_take && takes[b];
    if (fixed_sizes && all_take) {
      for (int a = 0; a < D; ++a) assert(middle[a] >= 1 && middle[a] <= count[a] - 2);
      switch (shapes) {
// (Unformatted: clang-format spaces the template's angle brackets as comparisons.)
// clang-format off
#define PDSGEN_FIXED_GRID(s0, s1, s2)                                                         \
  case s0 + 4 * s1 + 16 * s2:                                                                 \
    return fixed(FixedGrid<s0 == 2 ? 4 : 3, s1 == 2 ? 4 : 3, s2 == 2 ? 4 : 3, s0 == 0 ? 2 : 3, \
                           s1 == 0 ? 2 : 3, s2 == 0 ? 2 : 3>{});
#define PDSGEN_FIXED_GRID_ROW(s1, s2) \
  PDSGEN_FIXED_GRID(0, s1, s2) PDSGEN_FIXED_GRID(1, s1, s2) PDSGEN_FIXED_GRID(2, s1, s2)
        PDSGEN_FIXED_GRID_ROW(0, 0)
        PDSGEN_FIXED_GRID_ROW(1, 0)
        PDSGEN_FIXED_GRID_ROW(2, 0)
        PDSGEN_FIXED_GRID_ROW(0, 1)
        PDSGEN_FIXED_GRID_ROW(1, 1)
        PDSGEN_FIXED_GRID_ROW(2, 1)
        PDSGEN_FIXED_GRID_ROW(0, 2)
        PDSGEN_FIXED_GRID_ROW(1, 2)
        PDSGEN_FIXED_GRID_ROW(2, 2)
#undef PDSGEN_FIXED_GRID_ROW
#undef PDSGEN_FIXED_GRID
        // clang-format on
        default:
          break;
      }
    }
  }
  {
    double value[kMostGridPoints];
    interpolate_runs(count, texels, pick, weight, run, value);
    run_extremes(count, middle, value, least, most);
  }
  for (int b = 0; b <= kChildren; ++b) {
    if (!takes[b]) {
      least[b] = kNoPoint;
      most[b] = -kNoPoint;
      double box_lo[D], box_hi[D];
      box(b, box_lo, box_hi);
      for_each_texel(box_lo, box_hi, [&](double v) {
        least[b] = std::min(least[b], v);
        most[b] = std::max(most[b], v);
      });
    }
  }
  return split_radii(least, most, child_lower);
}

}  // namespace pdsgen::detail
