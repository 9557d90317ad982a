// Metrics of a periodic point set (man/pdsanalyze.1): distances, coverage, maximality by
// exact Voronoi cells, the periodogram and its radial statistics, and the pair correlation.
// Standard library only: no file formats, no printing. Reused by other tools and the tests.
#pragma once

#include <array>
#include <cstddef>
#include <string>
#include <vector>

namespace pdsgen::analyze {

// A point set on a periodic box [0, extent_0) x ... ; coordinates outside are wrapped.
struct Points {
  int dimension = 2;                      // 2 or 3
  std::array<double, 3> extent{1, 1, 1};  // tile size per axis, > 0
  std::vector<double> positions;          // interleaved, size() * dimension values
  std::size_t size() const { return dimension > 0 ? positions.size() / dimension : 0; }
};

enum class SpectrumMethod {
  automatic,  // direct sum when N * frequencies <= kDirectBudget, otherwise the NUFFT
  direct,     // exact direct sum (O(N F))
  fft,        // Gaussian-gridding NUFFT (error below 1e-9 of N)
};

// Direct sums up to this many point-frequency terms (about 0.3 s on one core).
inline constexpr double kDirectBudget = 1.5e8;
// --spectrum direct is refused beyond this many terms (about 10 s): the NUFFT is then the way.
inline constexpr double kDirectLimit = 30 * kDirectBudget;
// The highest PointOptions::max_frequency accepted, in units of 1 / a (32 times the default).
inline constexpr double kMaxFrequency = 64;

struct PointOptions {
  // Minimum distance R (box units); 0 means "the measured minimum distance".
  double radius = 0.0;
  // Highest frequency of the periodogram, in units of 1 / a where a = (V / N)^(1/d) is the mean
  // spacing; in (0, kMaxFrequency]. The default covers the blue-noise peak (near 0.7 / a at
  // saturation) and its first oscillation.
  double max_frequency = 2.0;
  SpectrumMethod method = SpectrumMethod::automatic;
  // Memory budget for the NUFFT grid in bytes; max_frequency is lowered to fit (reported).
  double max_spectrum_bytes = 2.5e9;
  // Bins of g(r) per R, up to 3R.
  int pair_bins_per_radius = 40;
  // The most a stored coordinate may differ from the point it stands for (half a float's
  // spacing for float files; 0 for exact doubles). Distances within 2 sqrt(d) times this of R
  // count as R: a pair is close, and a hole leaves room for a point, only beyond the rounding.
  double coordinate_error = 0.0;
};

struct PointMetrics {
  int dimension = 2;
  std::array<double, 3> extent{1, 1, 1};
  std::size_t points = 0;
  double radius = 0;                  // R used for the scale-dependent figures
  double min_distance = 0;            // smallest torus distance between two points
  std::size_t close_pairs = 0;        // unordered pairs closer than R (reported, not refused)
  double coverage = 0;                // theta = N v(R/2) / V
  double coverage_vs_saturation = 0;  // theta / theta_J (0.547070 in 2D, 0.38413 in 3D)
  bool maximal = false;           // largest_empty_ball < R (1 - 1e-10): no room for another point
  double largest_empty_ball = 0;  // radius of the largest ball free of points (exact)
  std::array<double, 3> largest_empty_ball_center{0, 0, 0};
  double voronoi_volume = 0;     // sum of the Voronoi cells' volumes; equals V (a self-check)
  double normalized_radius = 0;  // R / d_hex (2D) or R / d_fcc (3D)

  // Periodogram P(f) = |sum_j exp(-2 pi i f.x_j)|^2 / N on the tile's frequency lattice.
  std::string spectrum_method;              // "direct" or "fft"
  double spectrum_max_frequency = 0;        // cycles per unit length actually covered
  std::array<int, 3> half_modes{0, 0, 0};   // the lattice k_a in [-K_a, K_a]
  std::vector<double> periodogram;          // row-major over (k_0 + K_0) fastest; P(0) = 0
  std::vector<double> spectrum_frequency;   // radial bin centres, cycles per unit length
  std::vector<double> spectrum_power;       // mean P in each bin (NaN where a bin is empty)
  std::vector<double> spectrum_anisotropy;  // 10 log10(var / mean^2) in each bin, dB
  double spectrum_low = 0;                  // mean P over 0 < |f| < 0.25 / R
  double spectrum_peak = 0;                 // largest bin mean
  double spectrum_peak_frequency = 0;       // its bin centre, cycles per unit length
  double effective_nyquist = 0;             // psa: relative to 1 / (2a)
  double oscillations = 0;                  // psa's Omega
  double anisotropy = 0;  // mean of spectrum_anisotropy over bins with >= 16 values

  // Pair correlation g(r), bin centres r (box units) up to 3R.
  std::vector<double> pair_r;
  std::vector<double> pair_g;
};

// Throws pdsgen::Error(invalid_argument) for an empty set, a bad dimension or extent, or a zero
// minimum distance with no radius given; for a max_frequency out of range or a direct sum of
// more than kDirectLimit terms; and when 64 or more points span less than half the tile along
// an axis: the tile is then almost surely wrong (uniform points fail this with probability
// about N / 2^(N-1), below 1e-17).
PointMetrics analyze_points(const Points& points, const PointOptions& options = {});

// Exact largest empty ball and Voronoi volume, exposed for tests. Returns the radius; writes the
// centre, the per-point nearest-neighbour distances and the total cell volume when non-null.
double largest_empty_ball(const Points& points, std::array<double, 3>* center,
                          std::vector<double>* nearest, double* volume);

// Bessel function J0 (absolute error below 1e-7), used by the oscillation metric.
double bessel_j0(double x);

}  // namespace pdsgen::analyze
