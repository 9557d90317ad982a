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

namespace pdsgen::detail {

// The cube root of x > 0 (finite) from + - * / only, within a few ulp (tested against
// std::cbrt): the exponent is split off by its bits, then Newton's iteration on the mantissa.
inline double plain_cbrt(double x) {
  assert(x > 0 && x <= std::numeric_limits<double>::max());
  // Denormals first become normal numbers (2^54 = (2^18)^3).
  double scale = 1.0;
  if (x < 0x1.0p-1000) {
    x *= 0x1.0p54;
    scale = 0x1.0p-18;
  }
  std::uint64_t bits;
  std::memcpy(&bits, &x, sizeof bits);
  const int exponent = static_cast<int>((bits >> 52) & 0x7ff) - 1023;
  // x = m * 2^(3k) with m in [1, 8): its cube root is cbrt(m) * 2^k.
  const int k = exponent >= 0 ? exponent / 3 : -((-exponent + 2) / 3);
  const std::uint64_t mantissa_bits =
      (bits & 0x000fffffffffffffULL) | (static_cast<std::uint64_t>(exponent - 3 * k + 1023) << 52);
  double m;
  std::memcpy(&m, &mantissa_bits, sizeof m);
  // A linear first guess of cbrt on [1, 8) is within 30 %; six Newton steps take that below an
  // ulp (the error squares at each step).
  double y = 1.0 + (m - 1.0) / 7.0;
  for (int i = 0; i < 6; ++i) y -= (y * y * y - m) / (3.0 * y * y);
  double power = 1.0;
  for (int i = 0; i < (k < 0 ? -k : k); ++i) power *= k < 0 ? 0.5 : 2.0;
  return y * power * scale;
}

// r from a density value w > 0: radius / w^(1/d), capped at radius_max.
inline double density_radius(int dimension, double radius, double radius_max, double w) {
  const double root = dimension == 2 ? std::sqrt(w) : plain_cbrt(w);
  return std::min(radius / root, radius_max);
}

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
      centres_inside(lo[a] / texel_[a] - 0.5, hi[a] / texel_[a] - 0.5, first[a], inside[a]);
      points *= inside[a] + 2;
    }
    if (points <= kMostCandidates) {
      std::int64_t k[D] = {};
      for (;;) {
        double x[D];
        for (int a = 0; a < D; ++a) {
          x[a] = k[a] == 0 ? lo[a] : k[a] == 1 ? hi[a] : centre(a, first[a] + k[a] - 2);
        }
        take(value_at(x));
        int a = 0;
        while (a < D && ++k[a] == inside[a] + 2) k[a++] = 0;
        if (a == D) break;
      }
    } else {
      for_each_texel(lo, hi, take);
    }
    return radius_range(least, most);
  }

  // The bounds of r over the box [lo, hi] (the parent) and the lower bound of r over each of its
  // 2^D halves (child c spans [lo, mid] on axis a where bit a of c is 0, [mid, hi] where it is
  // 1), into child_lower[c]. Bit for bit what bounds() gives for each box, except that where the
  // map is multilinear on the parent the parent takes the 3^D lattice of the children's corners
  // (the same extremes up to rounding). The boxes' candidate points lie on one grid per axis
  // (lo, mid, hi and the parent's texel centres), so each grid point is evaluated once and each
  // box takes its own candidates from it; min and max do not depend on the order.
  std::pair<double, double> split_bounds(const double* lo, const double* mid, const double* hi,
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
      const double u_lo = lo[a] / texel_[a] - 0.5, u_hi = hi[a] / texel_[a] - 0.5;
      // floor(u_lo) == floor(u_hi): no integer in (u_lo, u_hi], by truncations of shifted values.
      if (static_cast<std::int64_t>(u_lo + 2.0) != static_cast<std::int64_t>(u_hi + 2.0)) {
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

 private:
  // Points a box's bounds evaluate the map at, at most, before they take the texels instead.
  static constexpr std::int64_t kMostCandidates = D == 2 ? 16 : 27;
  // Positions per axis of split_bounds' grid: lo, mid, hi and up to 9 (3D) or 13 (2D) texel
  // centres, enough for every box that takes candidates (a box with more centres on one axis
  // has more than kMostCandidates points).
  static constexpr int kGridSide = D == 2 ? 16 : 12;

  // value_at's work on one axis at coordinate x: the offsets of the two texels it interpolates
  // between and the weight of the upper one. Points on a grid share it along each axis.
  struct AxisTerm {
    std::size_t lo, hi;
    double f;
  };
  AxisTerm axis_term(int a, double x) const {
    const double u = x / texel_[a] - 0.5;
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
    return {static_cast<std::size_t>(std::min(std::max(i, std::int64_t{0}), n_[a] - 1)) * stride_[a],
            static_cast<std::size_t>(std::min(std::max(j, std::int64_t{0}), n_[a] - 1)) * stride_[a],
            std::min(std::max(t, 0.0), 1.0)};
  }
  // The value from each axis' term (terms[a] for axis a): weights multiplied over the axes in
  // order and summed over the corners in order, the same doubles for the same terms.
  double interpolate(const AxisTerm* const* terms) const {
    double value = 0, smallest = kNoPoint, largest = -kNoPoint;
    for (int corner = 0; corner < (1 << D); ++corner) {
      double weight = 1;
      std::size_t index = 0;
      for (int a = 0; a < D; ++a) {
        const bool up = (corner >> a) & 1;
        weight *= up ? terms[a]->f : 1.0 - terms[a]->f;
        index += up ? terms[a]->hi : terms[a]->lo;
      }
      const double v = map_.values[index];
      value += weight * v;
      smallest = std::min(smallest, v);
      largest = std::max(largest, v);
    }
    return std::min(std::max(value, smallest), largest);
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
      const double u_lo = lo[a] / texel_[a] - 0.5 - 1e-9;
      const double u_hi = hi[a] / texel_[a] - 0.5 + 1e-9;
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
  std::size_t stride_[D] = {};
};

template <int D>
std::pair<double, double> SpacingField<D>::split_bounds(const double* lo, const double* mid,
                                                        const double* hi,
                                                        double* child_lower) const {
  constexpr int kChildren = 1 << D;
  // Each box on each axis spans one of three ranges: 0 [lo, mid], 1 [mid, hi], 2 [lo, hi]. Box
  // b < kChildren is child b, box kChildren the parent.
  const auto range = [](int b, int a) { return b == kChildren ? 2 : (b >> a) & 1; };
  const auto box = [&](int b, double* box_lo, double* box_hi) {
    for (int a = 0; a < D; ++a) {
      box_lo[a] = range(b, a) == 1 ? mid[a] : lo[a];
      box_hi[a] = range(b, a) == 0 ? mid[a] : hi[a];
    }
  };
  // Where the grid cannot hold the candidates (a parent across many texels; never the case by
  // the argument at kGridSide): bounds() of each box.
  const auto each = [&] {
    for (int b = 0; b < kChildren; ++b) {
      double box_lo[D], box_hi[D];
      box(b, box_lo, box_hi);
      child_lower[b] = bounds(box_lo, box_hi).first;
    }
    return bounds(lo, hi);
  };
  const bool lattice = multilinear_on(lo, hi);
  // Per axis and range: bounds()'s candidates in its order, as grid positions (0, 1, 2: lo, mid,
  // hi; 3 + j: the parent's j-th texel centre inside).
  int list[D][3][kGridSide];
  int length[D][3];
  std::int64_t first_centre[D];
  for (int a = 0; a < D; ++a) {
    for (int r = 0; r < 3; ++r) {
      list[a][r][0] = r == 1 ? 1 : 0;
      list[a][r][1] = r == 0 ? 1 : 2;
      length[a][r] = 2;
    }
    first_centre[a] = 0;
    if (lattice) {
      // The parent takes lo, mid and hi.
      list[a][2][1] = 1;
      list[a][2][2] = 2;
      length[a][2] = 3;
      continue;
    }
    const double u[3] = {lo[a] / texel_[a] - 0.5, mid[a] / texel_[a] - 0.5,
                         hi[a] / texel_[a] - 0.5};
    std::int64_t first[3], inside[3];
    centres_inside(u[0], u[1], first[0], inside[0]);
    centres_inside(u[1], u[2], first[1], inside[1]);
    centres_inside(u[0], u[2], first[2], inside[2]);
    if (inside[2] > kGridSide - 3) return each();
    first_centre[a] = first[2];
    for (int r = 0; r < 3; ++r) {
      length[a][r] = static_cast<int>(inside[r] + 2);
      for (int k = 2; k < length[a][r]; ++k) {
        // A half's centres are among the parent's (same u, monotone division).
        const std::int64_t j = first[r] + (k - 2) - first[2];
        if (j < 0 || j >= inside[2]) return each();
        list[a][r][k] = 3 + static_cast<int>(j);
      }
    }
  }
  // Which boxes take candidates (the others take texels, as in bounds()), and the grid positions
  // they use, packed per axis.
  bool takes[kChildren + 1];
  bool used[D][kGridSide] = {};
  std::int64_t total = 0;
  for (int b = 0; b <= kChildren; ++b) {
    std::int64_t points = 1;
    for (int a = 0; a < D; ++a) points *= length[a][range(b, a)];
    takes[b] = lattice || points <= kMostCandidates;
    if (!takes[b]) continue;
    total += points;
    for (int a = 0; a < D; ++a) {
      for (int k = 0; k < length[a][range(b, a)]; ++k) used[a][list[a][range(b, a)][k]] = true;
    }
  }
  AxisTerm term[D][kGridSide];
  int slot[D][kGridSide];
  int count[D];
  std::int64_t grid_points = 1;
  for (int a = 0; a < D; ++a) {
    count[a] = 0;
    for (int p = 0; p < kGridSide; ++p) {
      if (!used[a][p]) continue;
      const double x = p == 0 ? lo[a] : p == 1 ? mid[a] : p == 2 ? hi[a]
                                                           : centre(a, first_centre[a] + (p - 3));
      slot[a][p] = count[a];
      term[a][count[a]++] = axis_term(a, x);
    }
    grid_points *= count[a];
  }
  // The grid of used positions holds every candidate once; where it holds many unused points too
  // (boxes using different centres on different axes), evaluating it would cost more than the
  // boxes' own candidates.
  if (grid_points > total) return each();
  constexpr int kMostGridPoints = (kChildren + 1) * static_cast<int>(kMostCandidates);
  double value[kMostGridPoints];
  {
    int k[D] = {};
    for (int g = 0;; ++g) {
      const AxisTerm* terms[D];
      for (int a = 0; a < D; ++a) terms[a] = &term[a][k[a]];
      value[g] = interpolate(terms);
      int a = 0;
      while (a < D && ++k[a] == count[a]) k[a++] = 0;
      if (a == D) break;
    }
  }
  std::pair<double, double> parent_bounds;
  for (int b = 0; b <= kChildren; ++b) {
    double least = kNoPoint, most = -kNoPoint;
    const auto take = [&](double v) {
      least = std::min(least, v);
      most = std::max(most, v);
    };
    if (takes[b]) {
      // Offsets into value[] of each axis' candidates.
      int offset[D][kGridSide];
      for (int a = 0, stride = 1; a < D; stride *= count[a], ++a) {
        const int r = range(b, a);
        for (int k = 0; k < length[a][r]; ++k) offset[a][k] = slot[a][list[a][r][k]] * stride;
      }
      int k[D] = {};
      for (;;) {
        int g = 0;
        for (int a = 0; a < D; ++a) g += offset[a][k[a]];
        take(value[g]);
        int a = 0;
        while (a < D && ++k[a] == length[a][range(b, a)]) k[a++] = 0;
        if (a == D) break;
      }
    } else {
      double box_lo[D], box_hi[D];
      box(b, box_lo, box_hi);
      for_each_texel(box_lo, box_hi, take);
    }
    if (b == kChildren) {
      parent_bounds = radius_range(least, most);
    } else {
      child_lower[b] = radius_range(least, most).first;
    }
  }
  return parent_bounds;
}

}  // namespace pdsgen::detail
