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
    // Per axis: the texel centres strictly inside (lo, hi), as a first index and a count.
    std::int64_t first[D], inside[D];
    std::int64_t points = 1;
    for (int a = 0; a < D; ++a) {
      const double u_lo = lo[a] / texel_[a] - 0.5, u_hi = hi[a] / texel_[a] - 0.5;
      first[a] = static_cast<std::int64_t>(u_lo + 2.0) - 1;  // floor(u_lo) + 1
      inside[a] = std::max<std::int64_t>(0, static_cast<std::int64_t>(u_hi + 2.0) - 1 - first[a]);
      if (static_cast<double>(first[a] + inside[a] - 1) >= u_hi) --inside[a];  // u_hi a centre
      points *= inside[a] + 2;
    }
    if (points <= kMostCandidates) {
      std::int64_t k[D] = {};
      for (;;) {
        double x[D];
        for (int a = 0; a < D; ++a) {
          x[a] = k[a] == 0   ? lo[a]
                 : k[a] == 1 ? hi[a]
                             : (static_cast<double>(first[a] + k[a] - 2) + 0.5) * texel_[a];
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
  double value_at(const double* x) const;

  // r from a map value (the density's largest value gives the smallest r).
  double to_radius(double value) const {
    if (density_) return value > 0 ? density_radius(D, radius_, radius_max_, value) : kNoPoint;
    return std::min(value, radius_max_);
  }

 private:
  // Points a box's bounds evaluate the map at, at most, before they take the texels instead.
  static constexpr std::int64_t kMostCandidates = D == 2 ? 16 : 27;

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
double SpacingField<D>::value_at(const double* x) const {
  std::int64_t lo[D], hi[D];
  double f[D];
  for (int a = 0; a < D; ++a) {
    const double u = x[a] / texel_[a] - 0.5;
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
    lo[a] = std::min(std::max(i, std::int64_t{0}), n_[a] - 1);
    hi[a] = std::min(std::max(j, std::int64_t{0}), n_[a] - 1);
    f[a] = std::min(std::max(t, 0.0), 1.0);
  }
  double value = 0, smallest = kNoPoint, largest = -kNoPoint;
  for (int corner = 0; corner < (1 << D); ++corner) {
    double weight = 1;
    std::size_t index = 0;
    for (int a = 0; a < D; ++a) {
      const bool up = (corner >> a) & 1;
      weight *= up ? f[a] : 1.0 - f[a];
      index += static_cast<std::size_t>(up ? hi[a] : lo[a]) * stride_[a];
    }
    const double v = map_.values[index];
    value += weight * v;
    smallest = std::min(smallest, v);
    largest = std::max(largest, v);
  }
  return std::min(std::max(value, smallest), largest);
}

}  // namespace pdsgen::detail
