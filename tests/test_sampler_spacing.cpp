// Sampling with a spacing map (SamplerParams::spacing, src/core/SAMPLER.md "Variable density"):
// the constant map against the uniform run, the conflict rule on every pair, maximality under the
// rule on a probe grid, empty zero-density regions, determinism, thread counts, time prefixes and
// counts, bad parameters, the split's shared-grid bounds against bounds() of each box (bit for
// bit); and, tagged [statistical], the law against naive dart throwing with the
// same map (helpers/naive_rsa.cpp) and the saturation coverage on a piecewise-constant map.
//
// The map is evaluated here independently of the sampler (long double, std::pow), so a radius the
// sampler returns is checked against the definition, not against its own code.
#include <pdsgen/error.h>
#include <pdsgen/sampler.h>

#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <memory>
#include <string>
#include <tuple>
#include <vector>

#include "helpers/error_matcher.h"
#include "helpers/estimate.h"
#include "helpers/reference.h"
#include "sampler_model.h"
#include "spacing_field.h"

using pdsgen::Boundary;
using pdsgen::ConflictRule;
using pdsgen::SamplerParams;
using pdsgen::SpacingKind;
using pdsgen::SpacingMap;
using pdsgen::StopRule;

namespace {

const double kPi = 3.141592653589793238462643383279502884;

// The map's definition (sampler.h): texel centres at (i + 0.5) * extent / size, linear per axis,
// wrapped when periodic, clamped to the edge texels when bounded; density: r = radius / w^(1/d)
// capped at radius_max, none where w = 0; radius map: r = the value, capped.
struct Reference {
  SamplerParams p;
  double r_max = 0;

  long double value_at(const double* x) const {
    const SpacingMap& m = *p.spacing;
    long double sum = 0;
    const int d = p.dimension;
    long i0[3] = {0, 0, 0}, i1[3] = {0, 0, 0};
    long double f[3] = {0, 0, 0};
    for (int a = 0; a < d; ++a) {
      const long n = static_cast<long>(m.size[a]);
      const long double u = static_cast<long double>(x[a]) * n / p.extent[a] - 0.5L;
      long lo = static_cast<long>(std::floor(u));
      long double t = u - lo;
      long hi = lo + 1;
      if (p.boundary == Boundary::periodic) {
        lo = (lo + n) % n;
        hi = hi % n;
      } else {
        if (lo < 0) t = 0;
        if (hi > n - 1) t = 0;
        lo = std::clamp(lo, 0L, n - 1);
        hi = std::clamp(hi, 0L, n - 1);
      }
      i0[a] = lo;
      i1[a] = hi;
      f[a] = t;
    }
    for (int corner = 0; corner < (1 << d); ++corner) {
      long double weight = 1;
      std::size_t index = 0, stride = 1;
      for (int a = 0; a < d; ++a) {
        const bool up = (corner >> a) & 1;
        weight *= up ? f[a] : 1 - f[a];
        index += static_cast<std::size_t>(up ? i1[a] : i0[a]) * stride;
        stride *= m.size[a];
      }
      sum += weight * m.values[index];
    }
    return sum;
  }

  // r(x), or 0 where no point may be.
  double radius_at(const double* x) const {
    const long double v = value_at(x);
    if (p.spacing->kind == SpacingKind::radius)
      return static_cast<double>(std::min<long double>(v, r_max));
    if (!(v > 1e-30L)) return 0;
    const long double r = p.radius * std::pow(v, -1.0L / p.dimension);
    return static_cast<double>(std::min<long double>(r, r_max));
  }

  long double reach(long double a, long double b) const {
    return p.conflict == ConflictRule::sum ? (a + b) / 2 : std::max(a, b);
  }
};

// A map of n texels per axis from f(u) on [0, 1)^d (u the texel centre over the box).
template <typename F>
std::shared_ptr<SpacingMap> make_map(int d, std::size_t n, SpacingKind kind, F f,
                                     double radius_max = 0) {
  auto m = std::make_shared<SpacingMap>();
  m->kind = kind;
  m->size = {n, n, d == 3 ? n : 0};
  m->radius_max = radius_max;
  const std::size_t nz = d == 3 ? n : 1;
  for (std::size_t z = 0; z < nz; ++z) {
    for (std::size_t y = 0; y < n; ++y) {
      for (std::size_t x = 0; x < n; ++x) {
        const double u[3] = {(x + 0.5) / n, (y + 0.5) / n, (z + 0.5) / n};
        m->values.push_back(static_cast<float>(f(u)));
      }
    }
  }
  return m;
}

// A smooth periodic density between 1 and ratio^d (radius from `radius` down to radius / ratio).
std::shared_ptr<SpacingMap> wave_map(int d, double ratio, std::size_t n = 16) {
  const double top = std::pow(ratio, d);
  return make_map(d, n, SpacingKind::density, [=](const double* u) {
    double s = 1;
    for (int a = 0; a < d; ++a) s *= 0.5 + 0.5 * std::cos(2 * kPi * u[a]);
    return 1 + (top - 1) * s;
  });
}

// wave_map() with its shape to the eighth power: a narrower peak, where fewer points crowd,
// centred a quarter of the box from its corner, so that with two cells per axis it lies inside
// one cell and its neighbours see only its tail.
std::shared_ptr<SpacingMap> peak_map(int d, double ratio) {
  const double top = std::pow(ratio, d);
  return make_map(d, 16, SpacingKind::density, [=](const double* u) {
    double s = 1;
    for (int a = 0; a < d; ++a) s *= 0.5 + 0.5 * std::cos(2 * kPi * (u[a] - 0.25));
    return 1 + (top - 1) * std::pow(s, 8);
  });
}

// Density 1 with a block of 0 (no points) and a block of 4 (half or 0.63 the radius).
std::shared_ptr<SpacingMap> blocks_map(int d) {
  return make_map(d, 8, SpacingKind::density, [](const double* u) {
    if (u[0] < 0.25 && u[1] < 0.5) return 0.0;
    if (u[0] > 0.5 && u[1] > 0.5) return 4.0;
    return 1.0;
  });
}

SamplerParams base(int d, Boundary boundary, double side, std::shared_ptr<SpacingMap> map,
                   ConflictRule rule, std::uint64_t seed = 7) {
  SamplerParams p;
  p.dimension = d;
  p.extent = {side, side * 0.875, d == 3 ? side * 0.75 : 0.0};
  p.radius = 1;
  p.boundary = boundary;
  p.seed = seed;
  p.spacing = std::move(map);
  p.conflict = rule;
  return p;
}

Reference reference_of(const SamplerParams& p) {
  Reference ref{p, p.spacing->radius_max};
  if (ref.r_max == 0) {
    float least = 1e30f, most = 0;
    for (float v : p.spacing->values) {
      if (v > 0) least = std::min(least, v);
      most = std::max(most, v);
    }
    ref.r_max = p.spacing->kind == SpacingKind::density
                    ? p.radius * std::pow(static_cast<double>(least), -1.0 / p.dimension)
                    : most;
  }
  return ref;
}

// Every pair of points satisfies the rule with the radii returned, the radii are the map's at
// the points (within rounding), and no point lies where the density is 0.
void check_rule(const pdsgen::PointSet& s, const Reference& ref) {
  const int d = ref.p.dimension;
  REQUIRE(s.radii.size() == s.size());
  for (std::size_t i = 0; i < s.size(); ++i) {
    const double r = ref.radius_at(s.point(i));
    REQUIRE(r > 0);
    REQUIRE(std::fabs(s.radii[i] - r) <= 1e-12 * r);
  }
  std::size_t violations = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    for (std::size_t j = i + 1; j < s.size(); ++j) {
      const long double reach = ref.reach(s.radii[i], s.radii[j]);
      const long double d2 = pdsgen_test::reference_distance2(
          d, ref.p.extent, ref.p.boundary == Boundary::periodic, s.point(i), s.point(j));
      if (d2 < reach * reach) ++violations;
    }
  }
  CHECK(violations == 0);
}

// Maximality under the rule on a probe grid of spacing `step`: every probe where the density is
// positive conflicts with some point (within a relative 1e-9 of the radii, the rounding between
// this evaluation of the map and the sampler's). What it can miss: a free region that holds no
// probe, i.e. one narrower than `step` on some axis; the run's own saturation is what guarantees
// there is none.
std::size_t uncovered_probes(const pdsgen::PointSet& s, const Reference& ref, double step) {
  const int d = ref.p.dimension;
  const bool periodic = ref.p.boundary == Boundary::periodic;
  // The points in buckets of side >= r_max: every point a probe can conflict with lies in the
  // 3^d buckets around the probe's.
  std::array<long, 3> cells{1, 1, 1};
  for (int a = 0; a < d; ++a) {
    cells[a] = std::max(1L, static_cast<long>(ref.p.extent[a] / ref.r_max));
  }
  const auto bucket = [&](const double* x, int a) {
    return std::min(cells[a] - 1, static_cast<long>(x[a] / ref.p.extent[a] * cells[a]));
  };
  std::vector<std::vector<std::size_t>> buckets(cells[0] * cells[1] * cells[2]);
  for (std::size_t i = 0; i < s.size(); ++i) {
    long flat = 0;
    for (int a = d - 1; a >= 0; --a) flat = flat * cells[a] + bucket(s.point(i), a);
    buckets[flat].push_back(i);
  }
  std::array<long, 3> n{1, 1, 1};
  for (int a = 0; a < d; ++a) n[a] = static_cast<long>(ref.p.extent[a] / step);
  std::size_t missed = 0;
  for (long z = 0; z < n[2]; ++z) {
    for (long y = 0; y < n[1]; ++y) {
      for (long x = 0; x < n[0]; ++x) {
        const long k[3] = {x, y, z};
        double q[3] = {0, 0, 0};
        for (int a = 0; a < d; ++a) q[a] = (k[a] + 0.5) * ref.p.extent[a] / n[a];
        const double rq = ref.radius_at(q);
        if (rq == 0) continue;
        bool covered = false;
        for (int near = 0; near < (d == 2 ? 9 : 27) && !covered; ++near) {
          const long offset[3] = {near % 3 - 1, near / 3 % 3 - 1, near / 9 - 1};
          long flat = 0;
          bool inside = true;
          for (int a = d - 1; a >= 0; --a) {
            long c = bucket(q, a) + offset[a];
            if (c < 0 || c >= cells[a]) {
              inside = inside && periodic;
              c = (c + cells[a]) % cells[a];
            }
            flat = flat * cells[a] + c;
          }
          if (!inside) continue;
          for (std::size_t i : buckets[flat]) {
            const long double reach = ref.reach(rq, s.radii[i]) * (1 + 1e-9L);
            if (pdsgen_test::reference_distance2(d, ref.p.extent, periodic, q, s.point(i)) <
                reach * reach) {
              covered = true;
              break;
            }
          }
        }
        if (!covered) ++missed;
      }
    }
  }
  return missed;
}

std::vector<ConflictRule> rules() {
  return {ConflictRule::max, ConflictRule::sum};
}

}  // namespace

TEST_CASE("plain_cbrt agrees with the C library", "[spacing]") {
  for (double x : {1e-310, 1e-300, 1e-20, 0.001, 0.5, 1.0, 2.0, 7.999, 8.0, 27.0, 1000.0, 1e20,
                   1e300, 1.7e308}) {
    const double want = std::cbrt(x);
    CHECK(std::fabs(pdsgen::detail::plain_cbrt(x) - want) <= 4e-16 * want);
  }
  // Monotone enough for the bounds: a sweep of one decade.
  double previous = 0;
  for (int i = 1; i <= 10000; ++i) {
    const double y = pdsgen::detail::plain_cbrt(1 + i * 9e-4);
    CHECK(y >= previous);
    previous = y;
  }
}

#if defined(__SSE2__) && !defined(PDSGEN_NO_SIMD)
// The two-lane form against plain_cbrt, bit for bit: every binary exponent (the division by 3 as
// a product, the remainders 0, 1, 2), several mantissas each, and denormals; the lanes apart.
TEST_CASE("plain_cbrt_2 gives plain_cbrt's doubles in each lane", "[spacing]") {
  int checked = 0;
  for (int e = -1074; e <= 1023; ++e) {
    for (double mantissa : {1.0, 1.25, 1.5, 1.9999999999999998, 1.3333333333333333}) {
      const double x = std::ldexp(mantissa, e), other = std::ldexp(1.7, -e / 2);
      if (!(x > 0) || std::isinf(x)) continue;
      double got[2];
      _mm_storeu_pd(got, pdsgen::detail::plain_cbrt_2(_mm_set_pd(other, x)));
      const double want[2] = {pdsgen::detail::plain_cbrt(x), pdsgen::detail::plain_cbrt(other)};
      CHECK(std::memcmp(got, want, sizeof got) == 0);
      ++checked;
    }
  }
  CHECK(checked > 10000);
}
#endif

namespace {

// value_at's arithmetic as one loop per point (the form SpacingField had before it shared the
// per-axis work along grids): the same doubles are what keep the sampler's bytes.
template <int D>
double value_by_point(const SamplerParams& p, const double* x) {
  const SpacingMap& m = *p.spacing;
  std::int64_t lo[D], hi[D];
  double f[D];
  std::size_t stride[D];
  for (int a = 0, s = 1; a < D; s *= static_cast<int>(m.size[a]), ++a) {
    stride[a] = static_cast<std::size_t>(s);
    const auto n = static_cast<std::int64_t>(m.size[a]);
    const double texel = p.extent[a] / static_cast<double>(n);
    const double u = x[a] * (1 / texel) - 0.5;
    std::int64_t i = static_cast<std::int64_t>(u + 1.0) - 1;
    double t = u - static_cast<double>(i);
    std::int64_t j = i + 1;
    if (p.boundary == Boundary::periodic) {
      if (i < 0) i += n;
      if (j >= n) j -= n;
    } else if (i < 0 || j >= n) {
      i = j = i < 0 ? 0 : n - 1;
      t = 0;
    }
    lo[a] = std::min(std::max(i, std::int64_t{0}), n - 1);
    hi[a] = std::min(std::max(j, std::int64_t{0}), n - 1);
    f[a] = std::min(std::max(t, 0.0), 1.0);
  }
  double value = 0, smallest = INFINITY, largest = -INFINITY;
  for (int corner = 0; corner < (1 << D); ++corner) {
    double weight = 1;
    std::size_t index = 0;
    for (int a = 0; a < D; ++a) {
      const bool up = (corner >> a) & 1;
      weight *= up ? f[a] : 1.0 - f[a];
      index += static_cast<std::size_t>(up ? hi[a] : lo[a]) * stride[a];
    }
    const double v = m.values[index];
    value += weight * v;
    smallest = std::min(smallest, v);
    largest = std::max(largest, v);
  }
  return std::min(std::max(value, smallest), largest);
}

// Two bounds of r that are the minimum (maximum) of the same points' values, computed with
// different roundings: split_bounds interpolates one axis at a time and takes a texel centre's
// value exactly, bounds() evaluates value_at at each point. Two sources of difference:
// - the arithmetic: about 12 ulp of the value (each of the D steps rounds its two products and
//   their sum, value_at its 2^D products of D weights and their sum), which r = radius /
//   w^(1/d) shrinks and the cube root adds a few ulp to: well under 1e-13 relative;
// - value_at's coordinate of a centre, u = x (1 / texel) - 0.5 for x = (i + 0.5) texel, is off by
//   up to an ulp of u (u < 16 here: 4e-15), which moves the value by that times the difference
//   of neighbouring texels (< 2.1 here): < 1e-14 absolute in the map's value, so in r for a
//   radius map, and under 1e-13 relative in r for these density maps (w >= 0.05).
// Both are far below the covers' margin of 1e-12, which is what the sampler needs.
bool same_up_to_rounding(double got, double want) {
  if (std::isinf(want) || std::isinf(got)) return got == want;
  return std::abs(got - want) <= 1e-13 * std::abs(want) + 1e-14;
}

// split_bounds() against bounds() of the parent and of each child, up to rounding, and
// The split and grid bounds tests' own random numbers (SplitMix64's steps).
struct TestDraws {
  std::uint64_t state;
  std::uint64_t next() {
    std::uint64_t z = (state += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
};

// A map of 5 x 6 (x 7) texels of side `texel` over a box as large, with some zeros (no point),
// ties and spread values (radii at least 0.01), as sampler parameters.
template <int D>
SamplerParams random_map_params(Boundary boundary, SpacingKind kind, double texel,
                                TestDraws& draw) {
  auto map = std::make_shared<SpacingMap>();
  map->kind = kind;
  SamplerParams p;
  p.dimension = D;
  p.radius = 1;
  p.boundary = boundary;
  std::size_t texels = 1;
  for (int a = 0; a < D; ++a) {
    map->size[a] = 5 + a;
    p.extent[a] = texel * static_cast<double>(map->size[a]);
    texels *= map->size[a];
  }
  for (std::size_t i = 0; i < texels; ++i) {
    const std::uint64_t pick = draw.next() % 8;
    map->values.push_back(pick == 0   ? 0.0f
                          : pick == 1 ? 1.0f
                                      : static_cast<float>(0.05 + 2 * draw.uniform()));
  }
  if (kind == SpacingKind::radius) {
    for (float& v : map->values) v = std::max(v, 0.01f);
  }
  p.spacing = map;
  return p;
}

// value_at() against value_by_point(), bit for bit, on boxes made as the sampler makes them (dyadic
// sub-cells of a cell): maps whose texel centres fall on box faces and mid-planes (texel 2, cell
// 1), on no dyadic point (texel 1.3 or 0.37), and boxes across many texels.
// Returns how many boxes had no texel centre inside but a face on one (multilinear_on's case of
// hi on the next centre).
template <int D>
int check_split_bounds(Boundary boundary, SpacingKind kind, double texel, double cell,
                       std::uint64_t seed) {
  TestDraws draw{seed};
  const auto next = [&] { return draw.next(); };
  const auto uniform = [&] { return draw.uniform(); };
  const SamplerParams p = random_map_params<D>(boundary, kind, texel, draw);
  const SpacingMap& map = *p.spacing;
  const pdsgen::detail::SpacingField<D> field(p, 30.0);
  int multilinear_boxes = 0, checked = 0, faces_on_centres = 0;
  for (int trial = 0; trial < 4000; ++trial) {
    const int level = static_cast<int>(next() % 10);
    const double size = std::ldexp(1.0, -level);
    double lo[D], mid[D], hi[D];
    for (int a = 0; a < D; ++a) {
      const auto cells = static_cast<std::uint64_t>(p.extent[a] / cell);
      const double origin = static_cast<double>(next() % cells) * cell;
      const double corner = static_cast<double>(next() % (std::uint64_t{1} << level)) * size;
      lo[a] = origin + corner * cell;
      mid[a] = origin + (corner + 0.5 * size) * cell;
      hi[a] = origin + (corner + size) * cell;
      if (next() % 8 == 0) {
        // A box whose lo lies just below a texel centre, where the rounding of u = x / texel -
        // 0.5 decides between which texels lo lies.
        const auto k = static_cast<double>(next() % map.size[a]);
        lo[a] = std::nextafter((k + 0.5) * texel, 0.0);
        for (std::uint64_t steps = next() % 4; steps > 0; --steps) {
          lo[a] = std::nextafter(lo[a], 0.0);
        }
        if (lo[a] + size * cell <= p.extent[a]) {
          mid[a] = lo[a] + 0.5 * size * cell;
          hi[a] = lo[a] + size * cell;
        } else {
          lo[a] = origin + corner * cell;
        }
      }
    }
    double child_lower[1 << D];
    const std::pair<double, double> got = field.split_bounds(lo, mid, hi, child_lower);
    const bool multilinear = field.multilinear_on(lo, hi);
    // The case written out (bilinear_split, trilinear_split) takes exactly the multilinear
    // boxes, and gives the general one's doubles (split_bounds() takes it first).
    double written_lower[1 << D];
    std::pair<double, double> written;
    bool taken;
    if constexpr (D == 2) {
      taken = field.bilinear_split(lo, mid, hi, written_lower, written);
    } else {
      taken = field.trilinear_split(lo, mid, hi, written_lower, written);
    }
    CHECK(taken == multilinear);
    if (multilinear) {
      double lattice_lower[1 << D];
      const std::pair<double, double> lattice = field.lattice_split(lo, mid, hi, lattice_lower);
      CHECK(std::memcmp(&lattice, &written, sizeof written) == 0);
      CHECK(std::memcmp(lattice_lower, written_lower, sizeof written_lower) == 0);
      CHECK(std::memcmp(&lattice, &got, sizeof got) == 0);
      CHECK(std::memcmp(lattice_lower, child_lower, sizeof child_lower) == 0);
    }
    bool face_on_centre = false;
    for (int a = 0; a < D; ++a) {
      const double u_hi = hi[a] / texel - 0.5;
      face_on_centre = face_on_centre || u_hi == std::floor(u_hi);
    }
    faces_on_centres += multilinear && face_on_centre;
    for (int child = 0; child < (1 << D); ++child) {
      double child_lo[D], child_hi[D];
      for (int a = 0; a < D; ++a) {
        const bool up = (child >> a) & 1;
        child_lo[a] = up ? mid[a] : lo[a];
        child_hi[a] = up ? hi[a] : mid[a];
      }
      const double want = field.bounds(child_lo, child_hi).first;
      CHECK(same_up_to_rounding(child_lower[child], want));
      // What the covers need: no point of the child has a smaller r, up to that rounding.
      for (int k = 0; k < 4; ++k) {
        double x[D];
        for (int a = 0; a < D; ++a) {
          x[a] = child_lo[a] + uniform() * (child_hi[a] - child_lo[a]);
          if (boundary == Boundary::periodic) x[a] = std::fmod(x[a], p.extent[a]);
        }
        CHECK(field.radius_at(x) >= child_lower[child] * (1 - 1e-13));
      }
    }
    std::pair<double, double> want;
    if (multilinear) {
      // The parent takes the 3^D lattice of lo, mid and hi.
      ++multilinear_boxes;
      double least = INFINITY, most = -INFINITY;
      for (int k = 0; k < (D == 2 ? 9 : 27); ++k) {
        double x[D];
        for (int a = 0, rest = k; a < D; ++a, rest /= 3) {
          x[a] = rest % 3 == 0 ? lo[a] : rest % 3 == 1 ? mid[a] : hi[a];
        }
        least = std::min(least, field.value_at(x));
        most = std::max(most, field.value_at(x));
      }
      want = field.radius_range(least, most);
    } else {
      want = field.bounds(lo, hi);
    }
    CHECK(same_up_to_rounding(got.first, want.first));
    CHECK(same_up_to_rounding(got.second, want.second));
    // value_at at the box's faces, mid-planes and a point inside.
    for (int k = 0; k < 4; ++k) {
      double x[D];
      for (int a = 0; a < D; ++a) {
        x[a] = k == 0   ? lo[a]
               : k == 1 ? mid[a]
               : k == 2 ? hi[a]
                        : lo[a] + uniform() * (hi[a] - lo[a]);
        if (boundary == Boundary::periodic) x[a] = std::fmod(x[a], p.extent[a]);
      }
      const double v = field.value_at(x), w = value_by_point<D>(p, x);
      CHECK(std::memcmp(&v, &w, sizeof v) == 0);
    }
    ++checked;
  }
  // Both of split_bounds' paths ran.
  CHECK(multilinear_boxes > 100);
  CHECK(checked - multilinear_boxes > 100);
  return faces_on_centres;
}

}  // namespace

TEST_CASE("split bounds from one shared grid equal bounds() of each box", "[spacing]") {
  std::uint64_t seed = 1;
  int faces_on_centres[2] = {};
  for (Boundary boundary : {Boundary::periodic, Boundary::bounded}) {
    for (SpacingKind kind : {SpacingKind::density, SpacingKind::radius}) {
      for (double texel : {2.0, 1.3, 0.37}) {
        faces_on_centres[0] += check_split_bounds<2>(boundary, kind, texel, 1.0, ++seed);
        faces_on_centres[1] += check_split_bounds<3>(boundary, kind, texel, 1.0, ++seed);
      }
    }
  }
  // The texel-2 maps put faces on centres (hi on a centre, still multilinear).
  CHECK(faces_on_centres[0] > 100);
  CHECK(faces_on_centres[1] > 100);
}

// grid_bounds() against bounds() of each box, bit for bit: the grids of a cell's parts as the
// sampler makes them (faces that neighbouring boxes share, or not, by rounding), and grids of
// arbitrary boxes, some across many texels (bounds() then takes the texels) or overlapping.
template <int D>
void check_grid_bounds(Boundary boundary, SpacingKind kind, double texel, std::uint64_t seed) {
  using Field = pdsgen::detail::SpacingField<D>;
  TestDraws draw{seed};
  const auto next = [&] { return draw.next(); };
  const auto uniform = [&] { return draw.uniform(); };
  const SamplerParams p = random_map_params<D>(boundary, kind, texel, draw);
  const Field field(p, 30.0);
  int shared_faces = 0, many_texels = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const int count = 1 << (next() % 4);
    const bool parts = next() % 4 != 0;
    double lo[D][Field::kMostGridBoxes], hi[D][Field::kMostGridBoxes];
    for (int a = 0; a < D; ++a) {
      if (parts) {
        // A cell of side 1.0035 cut into `count` parts, as Sampler::parts_bounds() cuts it.
        const double cell = 1.0035, side = cell / count;
        const auto cells =
            std::max<std::uint64_t>(1, static_cast<std::uint64_t>(p.extent[a] / cell));
        const double origin = static_cast<double>(next() % cells) * cell;
        for (int k = 0; k < count; ++k) {
          lo[a][k] = origin + static_cast<double>(k) * side;
          hi[a][k] = lo[a][k] + 1.0 * side;
          shared_faces += k > 0 && lo[a][k] == hi[a][k - 1];
        }
      } else {
        for (int k = 0; k < count; ++k) {
          const double width = next() % 3 == 0 ? 6 * texel * uniform() : 0.4 * texel * uniform();
          lo[a][k] = (p.extent[a] - width) * uniform();
          hi[a][k] = lo[a][k] + width;
        }
      }
    }
    std::pair<double, double> got[64 * Field::kMostGridBoxes];
    field.grid_bounds(lo, hi, count, got);
    int boxes = 1;
    for (int a = 0; a < D; ++a) boxes *= count;
    for (int box = 0; box < boxes; ++box) {
      double box_lo[D], box_hi[D];
      bool wide = false;
      for (int a = 0, rest = box; a < D; ++a, rest /= count) {
        box_lo[a] = lo[a][rest % count];
        box_hi[a] = hi[a][rest % count];
        wide = wide || box_hi[a] - box_lo[a] > 3 * texel;
      }
      many_texels += wide;
      const std::pair<double, double> want = field.bounds(box_lo, box_hi);
      CHECK(std::memcmp(&got[box].first, &want.first, sizeof want.first) == 0);
      CHECK(std::memcmp(&got[box].second, &want.second, sizeof want.second) == 0);
    }
  }
  // Both kinds of grid ran.
  CHECK(shared_faces > 50);
  CHECK(many_texels > 20);
}

TEST_CASE("bounds of a grid of boxes equal bounds() of each box", "[spacing]") {
  std::uint64_t seed = 100;
  for (Boundary boundary : {Boundary::periodic, Boundary::bounded}) {
    for (SpacingKind kind : {SpacingKind::density, SpacingKind::radius}) {
      for (double texel : {2.0, 1.3, 0.37}) {
        check_grid_bounds<2>(boundary, kind, texel, ++seed);
        check_grid_bounds<3>(boundary, kind, texel, ++seed);
      }
    }
  }
}

namespace {

// texel_grid_split()'s fixed-size grid (3D, at most one texel centre inside the parent on each
// axis) against its loops (interpolate_runs, run_extremes), bit for bit: dyadic boxes of a
// cell of side `cell`, some with lo or hi moved onto a texel centre or a few ulp off it, and
// boxes of any size and place. Returns how many boxes had one centre inside on some axis, how
// many had one at mid, and how many had one on each axis.
std::array<int, 3> check_fixed_grid(Boundary boundary, SpacingKind kind, double texel, double cell,
                                    std::uint64_t seed) {
  TestDraws draw{seed};
  const auto next = [&] { return draw.next(); };
  const SamplerParams p = random_map_params<3>(boundary, kind, texel, draw);
  const pdsgen::detail::SpacingField<3> field(p, 30.0);
  std::array<int, 3> cases = {};
  for (int trial = 0; trial < 6000; ++trial) {
    const int level = static_cast<int>(next() % 6);
    const double size = std::ldexp(1.0, -level);
    double lo[3], mid[3], hi[3];
    for (int a = 0; a < 3; ++a) {
      const auto cells = static_cast<std::uint64_t>(p.extent[a] / cell);
      if (next() % 4 == 0) {
        const double width = (next() % 3 == 0 ? 2.5 : 1.1) * texel * draw.uniform();
        lo[a] = (p.extent[a] - width) * draw.uniform();
        mid[a] = lo[a] + 0.5 * width;
        hi[a] = lo[a] + width;
      } else {
        const double origin = static_cast<double>(next() % cells) * cell;
        const double corner = static_cast<double>(next() % (std::uint64_t{1} << level)) * size;
        lo[a] = origin + corner * cell;
        mid[a] = origin + (corner + 0.5 * size) * cell;
        hi[a] = origin + (corner + size) * cell;
      }
      const std::uint64_t move = next() % 8;
      if (move < 2) {
        // lo (move 0) or hi (1) on a texel centre or a few ulp off it.
        const auto k = static_cast<double>(next() % p.spacing->size[a]);
        double x = (k + 0.5) * texel;
        for (std::uint64_t steps = next() % 3; steps > 0; --steps) {
          x = std::nextafter(x, next() % 2 == 0 ? 0.0 : 1e9);
        }
        const double width = hi[a] - lo[a];
        if (move == 1) x = std::max(x - width, 0.0);
        if (x + width <= p.extent[a]) {
          lo[a] = x;
          mid[a] = x + 0.5 * width;
          hi[a] = x + width;
        }
      }
    }
    for (int a = 0; a < 3; ++a) assert(lo[a] < mid[a] && mid[a] < hi[a]);
    int ones = 0, at_mid = 0;
    bool small = true;
    for (int a = 0; a < 3; ++a) {
      // The centres strictly inside (lo, hi), as texel units count them.
      const double u_lo = lo[a] / texel - 0.5, u_hi = hi[a] / texel - 0.5;
      const double inside = std::ceil(u_hi) - std::floor(u_lo) - 1;
      small = small && inside <= 1;
      ones += inside == 1;
      at_mid += inside == 1 && mid[a] / texel - 0.5 == std::floor(mid[a] / texel - 0.5);
    }
    cases[0] += small && ones > 0;
    cases[1] += small && at_mid > 0;
    cases[2] += small && ones == 3;
    double fixed_lower[8], loop_lower[8];
    const std::pair<double, double> fixed = field.texel_grid_split(lo, mid, hi, fixed_lower);
    const std::pair<double, double> loops = field.texel_grid_split(lo, mid, hi, loop_lower, false);
    CHECK(std::memcmp(&fixed, &loops, sizeof fixed) == 0);
    CHECK(std::memcmp(fixed_lower, loop_lower, sizeof fixed_lower) == 0);
  }
  return cases;
}

}  // namespace

TEST_CASE("3D splits across a texel centre per axis: the fixed-size grid gives the loops' doubles",
          "[spacing]") {
  std::uint64_t seed = 200;
  std::array<int, 3> cases = {};
  for (Boundary boundary : {Boundary::periodic, Boundary::bounded}) {
    for (SpacingKind kind : {SpacingKind::density, SpacingKind::radius}) {
      // Texels of 1 and 0.5 put centres on dyadic mid-planes (a centre at mid), 2 on faces.
      for (double texel : {2.0, 1.0, 0.5, 1.3, 0.37}) {
        const std::array<int, 3> got = check_fixed_grid(boundary, kind, texel, 1.0, ++seed);
        for (int k = 0; k < 3; ++k) cases[k] += got[k];
      }
    }
  }
  // Each of the fixed grid's shapes ran: a centre inside a half, at mid, on every axis.
  CHECK(cases[0] > 5000);
  CHECK(cases[1] > 500);
  CHECK(cases[2] > 200);
}

TEST_CASE("a constant density map of 1 gives the uniform run's bytes", "[spacing]") {
  for (int d : {2, 3}) {
    for (Boundary boundary : {Boundary::periodic, Boundary::bounded}) {
      for (std::size_t texels : {std::size_t{1}, std::size_t{5}}) {
        for (StopRule stop : {StopRule::saturation, StopRule::time, StopRule::count}) {
          SamplerParams uniform = base(d, boundary, d == 2 ? 30 : 9, nullptr, ConflictRule::max);
          uniform.stop = stop;
          uniform.time = 0.7;
          uniform.count = 40;
          SamplerParams mapped = uniform;
          mapped.spacing =
              make_map(d, texels, SpacingKind::density, [](const double*) { return 1.0; });
          mapped.conflict = ConflictRule::sum;  // equal radii: the rules agree
          const pdsgen::PointSet a = pdsgen::sample(uniform);
          const pdsgen::PointSet b = pdsgen::sample(mapped);
          CHECK(a.positions == b.positions);
          CHECK(a.times == b.times);
          CHECK(a.radii.empty());
          CHECK(b.radii == std::vector<double>(b.size(), 1.0));
        }
      }
    }
  }
}

TEST_CASE("every pair satisfies the conflict rule, radii follow the map, zero density is empty",
          "[spacing]") {
  for (ConflictRule rule : rules()) {
    for (Boundary boundary : {Boundary::periodic, Boundary::bounded}) {
      const Reference wave2 = reference_of(base(2, boundary, 30, wave_map(2, 4), rule));
      check_rule(pdsgen::sample(wave2.p), wave2);
      const Reference blocks2 = reference_of(base(2, boundary, 30, blocks_map(2), rule));
      check_rule(pdsgen::sample(blocks2.p), blocks2);
      const Reference wave3 = reference_of(base(3, boundary, 10, wave_map(3, 2.5), rule));
      check_rule(pdsgen::sample(wave3.p), wave3);
      const Reference blocks3 = reference_of(base(3, boundary, 10, blocks_map(3), rule));
      check_rule(pdsgen::sample(blocks3.p), blocks3);
    }
  }
}

TEST_CASE("a radius map: radii in box units, capped at radius_max", "[spacing]") {
  for (ConflictRule rule : rules()) {
    auto map = make_map(
        2, 6, SpacingKind::radius, [](const double* u) { return 0.5 + 2.5 * u[0] * u[1]; }, 2.0);
    const Reference ref = reference_of(base(2, Boundary::bounded, 30, map, rule));
    const pdsgen::PointSet s = pdsgen::sample(ref.p);
    check_rule(s, ref);
    CHECK(*std::max_element(s.radii.begin(), s.radii.end()) <= 2.0);
    CHECK(*std::min_element(s.radii.begin(), s.radii.end()) >= 0.5);
    CHECK(uncovered_probes(s, ref, 0.1) == 0);
  }
}

TEST_CASE("saturation is maximal under the rule (probe grid)", "[spacing]") {
  for (ConflictRule rule : rules()) {
    for (Boundary boundary : {Boundary::periodic, Boundary::bounded}) {
      for (std::uint64_t seed : {1, 2}) {
        const Reference wave2 = reference_of(base(2, boundary, 20, wave_map(2, 4), rule, seed));
        CHECK(uncovered_probes(pdsgen::sample(wave2.p), wave2, 0.05) == 0);
        const Reference blocks2 = reference_of(base(2, boundary, 20, blocks_map(2), rule, seed));
        CHECK(uncovered_probes(pdsgen::sample(blocks2.p), blocks2, 0.05) == 0);
      }
      const Reference wave3 = reference_of(base(3, boundary, 8, wave_map(3, 2), rule));
      CHECK(uncovered_probes(pdsgen::sample(wave3.p), wave3, 0.16) == 0);
      const Reference blocks3 = reference_of(base(3, boundary, 8, blocks_map(3), rule));
      CHECK(uncovered_probes(pdsgen::sample(blocks3.p), blocks3, 0.16) == 0);
    }
  }
}

TEST_CASE("with a map: deterministic, the same bytes for 1, 2 and 3 threads", "[spacing]") {
  for (int d : {2, 3}) {
    for (ConflictRule rule : rules()) {
      for (Boundary boundary : {Boundary::periodic, Boundary::bounded}) {
        for (StopRule stop : {StopRule::saturation, StopRule::time, StopRule::count}) {
          SamplerParams p = base(d, boundary, d == 2 ? 80 : 16, wave_map(d, 2), rule);
          p.stop = stop;
          p.time = 0.8;
          p.count = 500;
          p.threads = 1;
          const pdsgen::PointSet one = pdsgen::sample(p);
          CHECK(pdsgen::sample(p).positions == one.positions);
          for (int threads : {2, 3}) {
            p.threads = threads;
            const pdsgen::PointSet many = pdsgen::sample(p);
            CHECK(many.positions == one.positions);
            CHECK(many.times == one.times);
            CHECK(many.radii == one.radii);
          }
        }
      }
    }
  }
}

TEST_CASE("with cells cut into parts (radius ratio 4 to 56): the rule, maximality, any threads",
          "[spacing]") {
  // Where r is small the engine cuts a cell into parts that propose on their own, and a part's
  // visit walks only the neighbouring parts within reach (SAMPLER.md, "Parts"): a point it
  // skipped but needed would show as a violation, a part left unresolved as a hole. At ratio
  // 20 in 3D (one rule and boundary each, as at 56: the densest cases) the cells where r is
  // least are cut into 8 x 8 x 8 parts, whose occupied parts are a word per plane. At 56 (a
  // narrower peak, peak_map) the parts of that cut would be more than 6 times as wide as r, so
  // the peak's cell is cut into 4 x 4 x 4 parts that keep their points by octant, of which a
  // visit walks only those within reach, next to cells of 8 x 8 x 8 parts (detail::part_level).
  // The run's statistics confirm each cut.
  for (ConflictRule rule : rules()) {
    for (Boundary boundary : {Boundary::periodic, Boundary::bounded}) {
      for (const auto& [d, ratio, side] :
           {std::tuple{2, 16.0, 4.5}, std::tuple{2, 4.0, 9.0}, std::tuple{3, 8.0, 4.0},
            std::tuple{3, 4.0, 5.0}, std::tuple{3, 20.0, 3.0}, std::tuple{3, 56.0, 2.8}}) {
        if (ratio > 16 && (rule == ConflictRule::max) != (boundary == Boundary::periodic)) {
          continue;
        }
        const auto map = ratio > 30 ? peak_map(d, ratio) : wave_map(d, ratio);
        const Reference ref = reference_of(base(d, boundary, side, map, rule));
        // The cell where r is least is cut at this level.
        REQUIRE(pdsgen::detail::max_part_level(ref.p) >= (ratio > 4 ? 2 : 1));
        if (d == 3 && ratio > 16) REQUIRE(pdsgen::detail::max_part_level(ref.p) == 3);
        REQUIRE(pdsgen::detail::octant_parts_possible(ref.p) == (ratio > (d == 2 ? 16 : 40)));
        SamplerParams p = ref.p;
        p.threads = 1;
        pdsgen::SampleStats stats;
        pdsgen::SampleOptions options;
        options.stats = &stats;
        const pdsgen::PointSet one = pdsgen::sample(p, options);
        // The run made the cuts named above: some cell into parts; at 20 and 56 in 3D some into
        // 8 x 8 x 8; by octant only at 56.
        CHECK(stats.parts > stats.cells);
        if (d == 3 && ratio > 16) CHECK(stats.finest_cut_cells > 0);
        CHECK((stats.octant_parts > 0) == (ratio > 40));
        check_rule(one, ref);
        CHECK(uncovered_probes(one, ref, d == 2 ? 0.04 : 0.15) == 0);
        p.threads = 3;
        const pdsgen::PointSet three = pdsgen::sample(p);
        CHECK(three.positions == one.positions);
        CHECK(three.times == one.times);
      }
    }
  }
}

TEST_CASE("with a map: a time stop is a prefix of saturation, a count its earliest points",
          "[spacing]") {
  for (int d : {2, 3}) {
    for (ConflictRule rule : rules()) {
      SamplerParams p = base(d, Boundary::periodic, d == 2 ? 40 : 10, wave_map(d, 3), rule, 3);
      const pdsgen::PointSet full = pdsgen::sample(p);
      REQUIRE(full.size() > 100);
      std::vector<double> sorted = full.times;
      std::sort(sorted.begin(), sorted.end());
      for (double tau : {sorted[full.size() / 3], 0.5 * sorted.back()}) {
        p.stop = StopRule::time;
        p.time = tau;
        const pdsgen::PointSet part = pdsgen::sample(p);
        std::vector<double> want_x, want_t, want_r;
        for (std::size_t i = 0; i < full.size(); ++i) {
          if (full.times[i] > tau) continue;
          want_x.insert(want_x.end(), full.point(i), full.point(i) + d);
          want_t.push_back(full.times[i]);
          want_r.push_back(full.radii[i]);
        }
        CHECK(part.positions == want_x);
        CHECK(part.times == want_t);
        CHECK(part.radii == want_r);
      }
      p.stop = StopRule::count;
      p.count = full.size() / 2;
      const pdsgen::PointSet first = pdsgen::sample(p);
      REQUIRE(first.size() == p.count);
      const double last = sorted[p.count - 1];
      std::vector<double> want_t;
      for (double t : full.times) {
        if (t <= last) want_t.push_back(t);
      }
      CHECK(first.times == want_t);
      // A count stops at a time first (it need not saturate): a tenth of the points takes far
      // fewer darts than saturation, which throws about three a point (a run that saturated
      // first would throw exactly as many), and is still the earliest points.
      SamplerParams saturating = p;
      saturating.stop = StopRule::saturation;
      pdsgen::SampleStats all, tenth;
      pdsgen::SampleOptions options;
      options.stats = &all;
      pdsgen::sample(saturating, options);
      p.count = full.size() / 10;
      options.stats = &tenth;
      const pdsgen::PointSet few = pdsgen::sample(p, options);
      std::vector<double> want_few;
      for (double t : full.times) {
        if (t <= sorted[p.count - 1]) want_few.push_back(t);
      }
      CHECK(few.times == want_few);
      CHECK(tenth.darts < all.darts / 2);
      p.count = full.size() + 1;
      CHECK_THROWS_MATCHES(pdsgen::sample(p), pdsgen::Error,
                           pdsgen_test::ErrorIs(pdsgen::ErrorCode::unsatisfiable, {"count"}));
    }
  }
}

TEST_CASE("bad spacing parameters name their field", "[spacing]") {
  const auto fails = [](const SamplerParams& p, pdsgen::ErrorCode code, const std::string& field) {
    CHECK_THROWS_MATCHES(p.validate(), pdsgen::Error, pdsgen_test::ErrorIs(code, {field}));
    CHECK_THROWS_MATCHES(pdsgen::sample(p), pdsgen::Error, pdsgen_test::ErrorIs(code, {field}));
  };
  const auto invalid = pdsgen::ErrorCode::invalid_argument;
  const auto with = [](auto change) {
    SamplerParams p = base(2, Boundary::periodic, 40, wave_map(2, 2), ConflictRule::max);
    auto map = std::make_shared<SpacingMap>(*p.spacing);
    change(p, *map);
    p.spacing = map;
    return p;
  };
  fails(with([](SamplerParams&, SpacingMap& m) { m.values[3] = NAN; }), invalid, "spacing");
  fails(with([](SamplerParams&, SpacingMap& m) { m.values[3] = INFINITY; }), invalid, "spacing");
  fails(with([](SamplerParams&, SpacingMap& m) { m.values[3] = -0.5f; }), invalid, "spacing");
  fails(with([](SamplerParams&, SpacingMap& m) { m.values.pop_back(); }), invalid, "spacing");
  fails(with([](SamplerParams&, SpacingMap& m) { m.size[1] = 0; }), invalid, "spacing");
  fails(with([](SamplerParams&, SpacingMap& m) { m.kind = SpacingKind::radius, m.values[0] = 0; }),
        invalid, "spacing");
  fails(with([](SamplerParams&, SpacingMap& m) { m.radius_max = 0.5; }), invalid, "radius_max");
  fails(with([](SamplerParams&, SpacingMap& m) { m.radius_max = NAN; }), invalid, "radius_max");
  fails(with([](SamplerParams&, SpacingMap& m) { m.radius_max = -1; }), invalid, "radius_max");
  // A periodic box needs every extent > 2 * the largest radius.
  fails(with([](SamplerParams&, SpacingMap& m) { m.radius_max = 20; }), invalid, "radius_max");
  fails(with([](SamplerParams& p, SpacingMap&) { p.conflict = static_cast<ConflictRule>(7); }),
        invalid, "conflict");
  // A ratio of radii whose buffers the budget cannot hold: refused before allocating.
  fails(with([](SamplerParams& p, SpacingMap& m) {
          p.dimension = 3;
          p.extent = {400, 400, 400};
          m.size = {2, 2, 2};
          m.values = {1, 1, 1, 1, 1, 1, 1, 1e9f};
          p.max_memory_bytes = std::uint64_t{1} << 30;
        }),
        pdsgen::ErrorCode::resource_limit, "max_memory_bytes");
  // The estimate counts the map's points: a dense map needs more than a sparse one.
  SamplerParams dense = with([](SamplerParams&, SpacingMap& m) {
    for (float& v : m.values) v = 16;
  });
  SamplerParams sparse = with([](SamplerParams&, SpacingMap& m) {
    for (float& v : m.values) v = 0.25;
  });
  CHECK(pdsgen::estimated_result_bytes(dense) > 30 * pdsgen::estimated_result_bytes(sparse));
  CHECK(pdsgen::estimated_peak_bytes(dense) > pdsgen::estimated_peak_bytes(sparse));
}

TEST_CASE("with a map the memory estimate bounds what the run returns", "[spacing]") {
  for (int d : {2, 3}) {
    for (ConflictRule rule : rules()) {
      const SamplerParams p = base(d, Boundary::bounded, d == 2 ? 60 : 16, blocks_map(d), rule);
      const pdsgen::PointSet s = pdsgen::sample(p);
      const double bytes = static_cast<double>(s.size()) * sizeof(double) * (d + 2);
      CHECK(bytes <= pdsgen::estimated_result_bytes(p));
      CHECK(pdsgen::estimated_result_bytes(p) < 3 * bytes);
    }
  }
}

// The law with a map, against naive dart throwing with the same map and rule
// (helpers/naive_rsa.cpp), stopped at a time: the points in each of four strips of the box
// (which the map makes differently dense) and the kinetics N(tau) at three times. Each estimate
// is a mean over M = 60 runs with fixed seeds; its standard error is s / sqrt(M) with s the
// sample standard deviation of the per-run counts (measured, so it includes the correlations
// that make Var(N) differ from Poisson), and two independent estimates are compared within
// 3 sqrt(se_1^2 + se_2^2): a 0.3 % event per comparison for a correct sampler (a little more
// with estimated variances), reproducible with the fixed seeds.
TEST_CASE("with a map the law is naive dart throwing's: counts by region and kinetics",
          "[spacing][statistical]") {
  struct Case {
    int dimension;
    Boundary boundary;
    double side;
  };
  const int runs = 60;
  const double stop = 2.0;
  const std::array<double, 3> kinetics{0.2, 0.7, stop};
  for (const Case c : {Case{2, Boundary::periodic, 24}, Case{2, Boundary::bounded, 24},
                       Case{3, Boundary::periodic, 9}, Case{3, Boundary::bounded, 9}}) {
    for (ConflictRule rule : rules()) {
      // Density 1 to 16 along x (radius 1 down to 1/4 in 2D, 0.4 in 3D), a little along y.
      auto map = make_map(c.dimension, 12, SpacingKind::density, [](const double* u) {
        return 1 + 15 * (0.5 + 0.5 * std::cos(2 * kPi * u[0])) * (0.75 + 0.25 * u[1]);
      });
      const SamplerParams base_p = base(c.dimension, c.boundary, c.side, map, rule);
      const Reference ref = reference_of(base_p);
      const auto strip = [&](const double* x) {
        return std::min(3, static_cast<int>(x[0] / base_p.extent[0] * 4));
      };
      std::vector<std::vector<double>> sampled(7), naive(7);
      for (int run = 0; run < runs; ++run) {
        SamplerParams p = base_p;
        p.seed = 100 + run;
        p.stop = StopRule::time;
        p.time = stop;
        const pdsgen::PointSet s = pdsgen::sample(p);
        const pdsgen_test::NaiveRun n = pdsgen_test::naive_rsa_spacing(
            c.dimension, p.extent, p.radius, ref.r_max,
            [&](const double* x) { return ref.radius_at(x); }, rule == ConflictRule::sum,
            c.boundary == Boundary::periodic, stop, ~std::uint64_t{0}, 5000 + run);
        std::array<double, 7> a{}, b{};
        for (std::size_t i = 0; i < s.size(); ++i) {
          a[strip(s.point(i))] += 1;
          for (int k = 0; k < 3; ++k) a[4 + k] += s.times[i] <= kinetics[k] ? 1 : 0;
        }
        for (std::size_t i = 0; i < n.times.size(); ++i) {
          b[strip(&n.positions[i * c.dimension])] += 1;
          for (int k = 0; k < 3; ++k) b[4 + k] += n.times[i] <= kinetics[k] ? 1 : 0;
        }
        for (int k = 0; k < 7; ++k) {
          sampled[k].push_back(a[k]);
          naive[k].push_back(b[k]);
        }
      }
      for (int k = 0; k < 7; ++k) {
        const pdsgen_test::Estimate e = pdsgen_test::estimate(sampled[k]);
        const pdsgen_test::Estimate f = pdsgen_test::estimate(naive[k]);
        INFO("dimension " << c.dimension
                          << (c.boundary == Boundary::periodic ? " periodic" : " bounded")
                          << (rule == ConflictRule::sum ? " sum" : " max") << ", "
                          << (k < 4 ? "strip " : "N(tau) at ") << (k < 4 ? k : kinetics[k - 4])
                          << ": sampler " << e.mean << " +- " << e.se << ", naive " << f.mean
                          << " +- " << f.se);
        CHECK(e.mean > 20);
        CHECK(std::fabs(e.mean - f.mean) <= 3 * std::hypot(e.se, f.se));
      }
    }
  }
}

// Saturation on a map that is constant on large regions: far from the regions' borders the
// process is uniform RSA at that region's radius, so the coverage there (points times the
// volume of a ball of radius r / 2, over the volume) is the uniform saturation value, 0.547070
// in 2D and 0.38413 in 3D (src/core/SAMPLER.md, "Reference values"), for both rules. Regions:
// density 1 and 16 (2D) or 3.375 (3D: radius 1 and 2/3) on the two halves along x, counted more
// than 5 (2D) or 3 (3D) of the largest radius from where the interpolation between them starts
// (pair correlations of RSA fade within a few radii). Compared within 3 combined errors as above
// (the reference's own error included). 80 runs in 3D: with 20 the standard error is itself
// estimated from few runs (0.00033 and 0.00055 at the same seeds for two builds whose corner
// splits differ), and the radius-1 half gives nearly one sample for both rules; the corner split
// with a map failed there at 3.4 combined errors, and gives -0.3 with 80. Two further sets of 80
// seeds (from 5000 and 9000) gave -2.6 to +0.4 with it and -1.6 to +0.9 without it, the paired
// differences of both signs.
TEST_CASE("with a piecewise-constant map the coverage far from borders is the uniform one",
          "[spacing][statistical]") {
  struct Case {
    int dimension;
    double side;
    double dense;
    double reference, reference_error;
    int runs;
    double margin;  // in units of the largest radius, 1
  };
  for (const Case c :
       {Case{2, 64, 16, 0.547070, 5e-6, 30, 5}, Case{3, 24, 3.375, 0.38413, 4e-5, 80, 3}}) {
    for (ConflictRule rule : rules()) {
      const std::size_t texels = 16;
      auto map = make_map(c.dimension, texels, SpacingKind::density,
                          [&](const double* u) { return u[0] < 0.5 ? 1.0 : c.dense; });
      SamplerParams p = base(c.dimension, Boundary::periodic, c.side, map, rule);
      p.extent = {c.side, c.side, c.side};
      // The value is constant between the centres of texels 0 and 7 (and 8 and 15).
      const double texel = c.side / texels;
      const double margin = c.margin;
      const std::array<std::array<double, 2>, 2> regions{
          {{0.5 * texel + margin, 7.5 * texel - margin},
           {8.5 * texel + margin, 15.5 * texel - margin}}};
      const std::array<double, 2> radius{1.0, std::pow(c.dense, -1.0 / c.dimension)};
      std::array<std::vector<double>, 2> theta;
      for (int run = 0; run < c.runs; ++run) {
        p.seed = 300 + run;
        const pdsgen::PointSet s = pdsgen::sample(p);
        for (int k = 0; k < 2; ++k) {
          std::size_t n = 0;
          for (std::size_t i = 0; i < s.size(); ++i) {
            n += s.point(i)[0] >= regions[k][0] && s.point(i)[0] < regions[k][1];
          }
          double volume = regions[k][1] - regions[k][0];
          for (int a = 1; a < c.dimension; ++a) volume *= p.extent[a];
          theta[k].push_back(n * pdsgen_test::reference_half_ball_volume(c.dimension, radius[k]) /
                             volume);
        }
      }
      for (int k = 0; k < 2; ++k) {
        const pdsgen_test::Estimate e = pdsgen_test::estimate(theta[k]);
        INFO("dimension " << c.dimension << (rule == ConflictRule::sum ? " sum" : " max")
                          << ", radius " << radius[k] << ": theta " << e.mean << " +- " << e.se
                          << " (uniform " << c.reference << ")");
        CHECK(std::fabs(e.mean - c.reference) <= 3 * std::hypot(e.se, c.reference_error));
      }
    }
  }
}

// At the deepest cut in 3D (8 x 8 x 8 parts, whose occupied parts are a word per plane): a
// constant density 512 under radius_max 1 puts every part there, r = 1/8 everywhere on a grid
// sized for 1, so the run is uniform RSA at radius 1/8 and its saturation coverage the uniform
// 3D value (a side of 26 r: finite-size bias below 1e-4; cells of side 1.1, parts of 1.1 r).
// One rule: with a single radius both are the same. Compared within 3 combined errors as above.
TEST_CASE("with 3D cells cut into 8 x 8 x 8 parts the coverage is the uniform one",
          "[spacing][statistical]") {
  const auto dense = [](const double*) { return 512.0; };
  auto map = make_map(3, 2, SpacingKind::density, dense, 1.0);
  const double side = 3.3;
  SamplerParams p = base(3, Boundary::periodic, side, map, ConflictRule::max);
  p.extent = {side, side, side};
  REQUIRE(pdsgen::detail::max_part_level(p) == 3);
  const double radius = 0.125;
  std::vector<double> theta;
  for (int run = 0; run < 60; ++run) {
    p.seed = 700 + run;
    const pdsgen::PointSet s = pdsgen::sample(p);
    theta.push_back(s.size() * pdsgen_test::reference_half_ball_volume(3, radius) /
                    (side * side * side));
  }
  const pdsgen_test::Estimate e = pdsgen_test::estimate(theta);
  INFO("theta " << e.mean << " +- " << e.se << " (uniform 0.38413)");
  CHECK(std::fabs(e.mean - 0.38413) <= 3 * std::hypot(e.se, 4e-5));
}
