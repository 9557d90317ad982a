// Mixed-radix and Bluestein FFTs, N-dimensional transforms and the type-1 non-uniform FFT used
// for point-set periodograms (see fft.h for the contracts).
#include "fft.h"

#include "pdsgen/constants.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace pdsgen::analyze {
namespace {

// exp(-2 pi i j / n) with the angle reduced exactly, so every root is correct to an ulp.
Complex root(std::size_t j, std::size_t n) {
  const double angle = -2.0 * kPi * static_cast<double>(j % n) / static_cast<double>(n);
  return {std::cos(angle), std::sin(angle)};
}

// Largest factor handled by the Stockham stages; longer prime factors go through Bluestein,
// whose cost does not grow with the factor.
constexpr std::size_t kMaxRadix = 13;

}  // namespace

struct Fft::Plan {
  std::size_t n = 1;
  std::vector<std::size_t> radices;
  std::vector<Complex> roots;  // roots[j] = exp(-2 pi i j / n)
  // Bluestein (n has a prime factor above kMaxRadix): X = chirp * (a conv b), a = x * chirp.
  bool bluestein = false;
  std::unique_ptr<Fft> sub;    // power-of-two transform of length m >= 2n - 1
  std::vector<Complex> chirp;  // exp(-pi i j^2 / n)
  std::vector<Complex> b_hat;  // FFT_m of conj(chirp) laid out for a cyclic convolution

  void stockham(Complex* x, Complex* y, std::size_t batch) const;
  void bluestein_one(Complex* x, Complex* work) const;
};

Fft::Fft(std::size_t n) : plan_(std::make_unique<Plan>()) {
  if (n == 0) throw std::invalid_argument("Fft: length 0");
  Plan& p = *plan_;
  p.n = n;
  std::size_t rest = n;
  while (rest % 4 == 0) {
    p.radices.push_back(4);
    rest /= 4;
  }
  for (std::size_t f = 2; f <= kMaxRadix && rest > 1; ++f) {
    while (rest % f == 0) {
      p.radices.push_back(f);
      rest /= f;
    }
  }
  if (rest > 1) {
    p.bluestein = true;
    p.radices.clear();
    std::size_t m = 1;
    while (m < 2 * n - 1) m *= 2;
    p.sub = std::make_unique<Fft>(m);
    p.chirp.resize(n);
    for (std::size_t j = 0; j < n; ++j) {
      // j^2 mod 2n keeps the angle small and exact for any n below 2^31.
      const std::size_t j2 = (j * j) % (2 * n);
      const double angle = -kPi * static_cast<double>(j2) / static_cast<double>(n);
      p.chirp[j] = {std::cos(angle), std::sin(angle)};
    }
    p.b_hat.assign(m, Complex{});
    p.b_hat[0] = std::conj(p.chirp[0]);
    for (std::size_t j = 1; j < n; ++j) p.b_hat[j] = p.b_hat[m - j] = std::conj(p.chirp[j]);
    p.sub->forward(p.b_hat.data());
  } else {
    p.roots.resize(n);
    for (std::size_t j = 0; j < n; ++j) p.roots[j] = root(j, n);
  }
}

Fft::~Fft() = default;
Fft::Fft(Fft&&) noexcept = default;
Fft& Fft::operator=(Fft&&) noexcept = default;
std::size_t Fft::size() const {
  return plan_->n;
}

// Stockham autosort, decimation in frequency: a stage of radix r splits each length-len
// sub-sequence into r sequences of length len / r, X[u + r k'] = DFT_{len/r}(w^(p u) sum_q
// x[p + q len/r] omega_r^(q u)). Output stays in natural order; `batch` sequences ride along
// interleaved. The result ends in x.
void Fft::Plan::stockham(Complex* x, Complex* y, std::size_t batch) const {
  std::size_t len = n;
  std::size_t s = batch;
  Complex* in = x;
  Complex* out = y;
  Complex omega[kMaxRadix * kMaxRadix];
  for (const std::size_t r : radices) {
    const std::size_t m = len / r;
    const std::size_t step = n / len;  // w_len^j = roots[j * step]
    if (r > 4) {
      for (std::size_t a = 0; a < r; ++a)
        for (std::size_t b = 0; b < r; ++b) omega[a * r + b] = root(a * b, r);
    }
    for (std::size_t p = 0; p < m; ++p) {
      Complex w[kMaxRadix];
      for (std::size_t u = 0; u < r; ++u) w[u] = roots[p * u * step];
      const Complex* src = in + s * p;
      Complex* dst = out + s * r * p;
      const std::size_t sm = s * m;
      for (std::size_t q = 0; q < s; ++q) {
        if (r == 2) {
          const Complex a0 = src[q], a1 = src[q + sm];
          dst[q] = a0 + a1;
          dst[q + s] = mul(a0 - a1, w[1]);
        } else if (r == 4) {
          const Complex a0 = src[q], a1 = src[q + sm], a2 = src[q + 2 * sm], a3 = src[q + 3 * sm];
          const Complex t0 = a0 + a2, t1 = a0 - a2, t2 = a1 + a3;
          const Complex t3{(a1 - a3).imag(), -(a1 - a3).real()};  // (a1 - a3) * -i
          dst[q] = t0 + t2;
          dst[q + s] = mul(t1 + t3, w[1]);
          dst[q + 2 * s] = mul(t0 - t2, w[2]);
          dst[q + 3 * s] = mul(t1 - t3, w[3]);
        } else if (r == 3) {
          constexpr double kSin60 = 0.86602540378443864676;
          const Complex a0 = src[q], a1 = src[q + sm], a2 = src[q + 2 * sm];
          const Complex t1 = a1 + a2;
          const Complex t2{kSin60 * (a1 - a2).imag(), -kSin60 * (a1 - a2).real()};
          const Complex base = a0 - 0.5 * t1;
          dst[q] = a0 + t1;
          dst[q + s] = mul(base + t2, w[1]);
          dst[q + 2 * s] = mul(base - t2, w[2]);
        } else {
          Complex a[kMaxRadix];
          for (std::size_t j = 0; j < r; ++j) a[j] = src[q + j * sm];
          for (std::size_t u = 0; u < r; ++u) {
            Complex sum = a[0];
            for (std::size_t j = 1; j < r; ++j) sum += mul(a[j], omega[u * r + j]);
            dst[q + u * s] = mul(sum, w[u]);
          }
        }
      }
    }
    len = m;
    s *= r;
    std::swap(in, out);
  }
  if (in != x) std::copy(in, in + n * batch, x);
}

void Fft::Plan::bluestein_one(Complex* x, Complex* work) const {
  const std::size_t m = sub->size();
  for (std::size_t j = 0; j < n; ++j) work[j] = mul(x[j], chirp[j]);
  std::fill(work + n, work + m, Complex{});
  sub->forward(work);
  for (std::size_t j = 0; j < m; ++j) work[j] = mul(work[j], b_hat[j]);
  sub->inverse(work);
  const double scale = 1.0 / static_cast<double>(m);
  for (std::size_t k = 0; k < n; ++k) x[k] = mul(work[k], chirp[k]) * scale;
}

void Fft::forward(Complex* data, std::size_t batch) const {
  const Plan& p = *plan_;
  if (p.n == 1) return;
  if (p.bluestein) {
    std::vector<Complex> seq(p.n), work(p.sub->size());
    for (std::size_t q = 0; q < batch; ++q) {
      for (std::size_t t = 0; t < p.n; ++t) seq[t] = data[q + batch * t];
      p.bluestein_one(seq.data(), work.data());
      for (std::size_t t = 0; t < p.n; ++t) data[q + batch * t] = seq[t];
    }
    return;
  }
  std::vector<Complex> work(p.n * batch);
  p.stockham(data, work.data(), batch);
}

void Fft::inverse(Complex* data, std::size_t batch) const {
  // ifft(x) = conj(fft(conj(x))), unnormalised.
  const std::size_t total = plan_->n * batch;
  for (std::size_t i = 0; i < total; ++i) data[i] = std::conj(data[i]);
  forward(data, batch);
  for (std::size_t i = 0; i < total; ++i) data[i] = std::conj(data[i]);
}

void fft_nd(std::vector<Complex>& data, const std::array<std::size_t, 3>& size, bool inverse) {
  const std::size_t total = size[0] * size[1] * size[2];
  if (data.size() != total) throw std::invalid_argument("fft_nd: size mismatch");
  auto run = [inverse](const Fft& f, Complex* d, std::size_t batch) {
    if (inverse) {
      f.inverse(d, batch);
    } else {
      f.forward(d, batch);
    }
  };
  // Axis 0: contiguous lines, transformed in blocks of rows laid side by side so the work
  // buffer is reused (a block of `batch` rows, interleaved through a gather).
  if (size[0] > 1) {
    const Fft f(size[0]);
    const std::size_t lines = total / size[0];
    constexpr std::size_t kBlock = 8;
    std::vector<Complex> buffer(size[0] * kBlock);
    for (std::size_t line = 0; line < lines; line += kBlock) {
      const std::size_t b = std::min(kBlock, lines - line);
      for (std::size_t q = 0; q < b; ++q)
        for (std::size_t t = 0; t < size[0]; ++t)
          buffer[q + b * t] = data[(line + q) * size[0] + t];
      run(f, buffer.data(), b);
      for (std::size_t q = 0; q < b; ++q)
        for (std::size_t t = 0; t < size[0]; ++t)
          data[(line + q) * size[0] + t] = buffer[q + b * t];
    }
  }
  // Axes 1 and 2: neighbouring lines are adjacent in memory, so a block of consecutive lines
  // is gathered with contiguous reads and transformed as one interleaved batch.
  for (int axis = 1; axis < 3; ++axis) {
    const std::size_t n = size[axis];
    if (n <= 1) continue;
    const Fft f(n);
    const std::size_t stride = axis == 1 ? size[0] : size[0] * size[1];
    const std::size_t outer = total / (stride * n);
    constexpr std::size_t kBlock = 32;
    std::vector<Complex> buffer(n * kBlock);
    for (std::size_t o = 0; o < outer; ++o) {
      Complex* base = data.data() + o * stride * n;
      for (std::size_t first = 0; first < stride; first += kBlock) {
        const std::size_t b = std::min(kBlock, stride - first);
        for (std::size_t t = 0; t < n; ++t)
          std::copy(base + first + stride * t, base + first + stride * t + b,
                    buffer.data() + b * t);
        run(f, buffer.data(), b);
        for (std::size_t t = 0; t < n; ++t)
          std::copy(buffer.data() + b * t, buffer.data() + b * t + b, base + first + stride * t);
      }
    }
  }
}

std::size_t next_fast_length(std::size_t n) {
  for (std::size_t m = std::max<std::size_t>(n, 1);; ++m) {
    std::size_t r = m;
    for (const std::size_t f : {2, 3, 5})
      while (r % f == 0) r /= f;
    if (r == 1) return m;
  }
}

namespace {

struct NufftAxis {
  int half = 0;           // K: modes -K..K
  std::size_t modes = 1;  // 2K + 1
  std::size_t grid = 1;   // oversampled grid length
  double tau = 1.0;       // Gaussian width parameter
};

NufftAxis nufft_axis(int half, int spread) {
  NufftAxis a;
  a.half = half;
  a.modes = 2 * static_cast<std::size_t>(half) + 1;
  // Grid lengths 2^a or 3 * 2^a: radix-4 stages are twice as fast as the 3s and 5s of a closer
  // fast length (8192^2 takes half the time of 8100^2), and an even length allows the
  // real-input packing below.
  const std::size_t need = std::max<std::size_t>(2 * a.modes, 2 * spread + 2);
  std::size_t pow2 = 2;
  while (pow2 < need) pow2 *= 2;
  a.grid = (pow2 / 4) * 3 >= need ? (pow2 / 4) * 3 : pow2;
  const double ratio = static_cast<double>(a.grid) / static_cast<double>(a.modes);
  // Greengard & Lee's choice of the Gaussian for oversampling ratio R and M modes:
  // tau = pi * M_sp / (M^2 R (R - 1/2)).
  a.tau = kPi * spread /
          (static_cast<double>(a.modes) * static_cast<double>(a.modes) * ratio * (ratio - 0.5));
  return a;
}

}  // namespace

double nufft_bytes(int dimension, const std::array<int, 3>& half_modes) {
  double grid = 1.0, out = 1.0;
  for (int a = 0; a < dimension; ++a) {
    const NufftAxis ax = nufft_axis(half_modes[a], 8);
    grid *= static_cast<double>(ax.grid);
    out *= static_cast<double>(ax.modes);
  }
  // The real grid (packed two values per complex) and the complex output.
  return grid * sizeof(double) + out * sizeof(Complex);
}

std::vector<Complex> nufft_type1(int dimension, const std::vector<double>& positions,
                                 const std::array<double, 3>& extent,
                                 const std::array<int, 3>& half_modes, int spread) {
  const int d = dimension;
  std::array<NufftAxis, 3> ax{};
  std::array<std::size_t, 3> grid_size{1, 1, 1};
  for (int a = 0; a < d; ++a) {
    ax[a] = nufft_axis(half_modes[a], spread);
    grid_size[a] = ax[a].grid;
  }
  // The gridded function is real: its values are stored two per complex number (x = 2j and
  // 2j + 1 as real and imaginary part of element j), so the transform runs on a complex array
  // half as long in x, and the full spectrum is recovered below (the real-input FFT trick).
  std::array<std::size_t, 3> packed_size = grid_size;
  packed_size[0] /= 2;
  std::vector<Complex> packed(packed_size[0] * packed_size[1] * packed_size[2]);
  // [complex.numbers]: an array of std::complex<double> may be accessed as an array of double.
  double* grid = reinterpret_cast<double*>(packed.data());
  const std::size_t width = 2 * static_cast<std::size_t>(spread);
  const std::size_t count = positions.size() / d;
  std::vector<double> weight(3 * width);
  std::vector<std::size_t> index(3 * width);
  for (std::size_t j = 0; j < count; ++j) {
    for (int a = 0; a < d; ++a) {
      const double h = 2.0 * kPi / static_cast<double>(ax[a].grid);
      double t = 2.0 * kPi * (positions[j * d + a] / extent[a]);
      t -= 2.0 * kPi * std::floor(t / (2.0 * kPi));
      const double cell = std::floor(t / h);
      const double delta = t - cell * h;
      const auto m0 = static_cast<long long>(cell);
      for (std::size_t l = 0; l < width; ++l) {
        const long long offset = static_cast<long long>(l) - spread + 1;
        const double dist = delta - static_cast<double>(offset) * h;
        weight[a * width + l] = std::exp(-dist * dist / (4.0 * ax[a].tau));
        const auto g = static_cast<long long>(ax[a].grid);
        index[a * width + l] = static_cast<std::size_t>(((m0 + offset) % g + g) % g);
      }
    }
    if (d == 2) {
      for (std::size_t ly = 0; ly < width; ++ly) {
        double* row = grid + index[width + ly] * grid_size[0];
        const double wy = weight[width + ly];
        for (std::size_t lx = 0; lx < width; ++lx) row[index[lx]] += weight[lx] * wy;
      }
    } else {
      for (std::size_t lz = 0; lz < width; ++lz) {
        const double wz = weight[2 * width + lz];
        for (std::size_t ly = 0; ly < width; ++ly) {
          double* row =
              grid + (index[2 * width + lz] * grid_size[1] + index[width + ly]) * grid_size[0];
          const double wyz = weight[width + ly] * wz;
          for (std::size_t lx = 0; lx < width; ++lx) row[index[lx]] += weight[lx] * wyz;
        }
      }
    }
  }
  fft_nd(packed, packed_size, false);
  // With Z the transform of the packed array and k' = k taken modulo the packed lengths:
  // G(k) = E(k') + exp(-2 pi i k_0 / grid_0) O(k'), E = (Z(k') + conj Z(-k')) / 2,
  // O = (Z(k') - conj Z(-k')) / 2i.
  auto unpack = [&](long long k0, long long k1, long long k2, const Complex& twiddle) {
    auto wrap = [](long long k, std::size_t n) {
      const auto g = static_cast<long long>(n);
      return static_cast<std::size_t>((k % g + g) % g);
    };
    const std::size_t a0 = wrap(k0, packed_size[0]), b0 = wrap(-k0, packed_size[0]);
    const std::size_t a1 = wrap(k1, packed_size[1]), b1 = wrap(-k1, packed_size[1]);
    const std::size_t a2 = wrap(k2, packed_size[2]), b2 = wrap(-k2, packed_size[2]);
    const Complex z = packed[(a2 * packed_size[1] + a1) * packed_size[0] + a0];
    const Complex zc = std::conj(packed[(b2 * packed_size[1] + b1) * packed_size[0] + b0]);
    const Complex e = 0.5 * (z + zc);
    const Complex o_times_2i = z - zc;
    const Complex o{0.5 * o_times_2i.imag(), -0.5 * o_times_2i.real()};
    return e + mul(twiddle, o);
  };

  // Deconvolve: F(k) = prod_a sqrt(pi / tau_a) exp(k_a^2 tau_a) / grid_a * G(k mod grid).
  std::array<std::vector<double>, 3> scale;
  std::array<std::size_t, 3> modes{1, 1, 1};
  for (int a = 0; a < 3; ++a) {
    if (a >= d) {
      scale[a].assign(1, 1.0);
      continue;
    }
    modes[a] = ax[a].modes;
    scale[a].resize(ax[a].modes);
    for (std::size_t i = 0; i < ax[a].modes; ++i) {
      const double k = static_cast<double>(i) - ax[a].half;
      scale[a][i] = std::sqrt(kPi / ax[a].tau) * std::exp(k * k * ax[a].tau) /
                    static_cast<double>(ax[a].grid);
    }
  }
  std::vector<Complex> twiddle(modes[0]);
  for (std::size_t i0 = 0; i0 < modes[0]; ++i0) {
    const auto g = static_cast<long long>(grid_size[0]);
    const long long k0 = static_cast<long long>(i0) - ax[0].half;
    twiddle[i0] = root(static_cast<std::size_t>((k0 % g + g) % g), grid_size[0]);
  }
  std::vector<Complex> out(modes[0] * modes[1] * modes[2]);
  for (std::size_t i2 = 0; i2 < modes[2]; ++i2) {
    const long long k2 = d == 3 ? static_cast<long long>(i2) - ax[2].half : 0;
    for (std::size_t i1 = 0; i1 < modes[1]; ++i1) {
      const long long k1 = static_cast<long long>(i1) - ax[1].half;
      const double s12 = scale[1][i1] * scale[2][i2];
      Complex* dst = out.data() + (i2 * modes[1] + i1) * modes[0];
      for (std::size_t i0 = 0; i0 < modes[0]; ++i0) {
        const long long k0 = static_cast<long long>(i0) - ax[0].half;
        dst[i0] = unpack(k0, k1, k2, twiddle[i0]) * (scale[0][i0] * s12);
      }
    }
  }
  return out;
}

std::vector<Complex> direct_type1(int dimension, const std::vector<double>& positions,
                                  const std::array<double, 3>& extent,
                                  const std::array<int, 3>& half_modes) {
  const int d = dimension;
  std::array<std::size_t, 3> modes{1, 1, 1};
  std::array<int, 3> half{0, 0, 0};
  for (int a = 0; a < d; ++a) {
    half[a] = half_modes[a];
    modes[a] = 2 * static_cast<std::size_t>(half_modes[a]) + 1;
  }
  const std::size_t count = positions.size() / d;
  // Per point: unit coordinates u_a = x_a / L_a and the step exp(-2 pi i u_0).
  std::vector<double> unit(count * 3, 0.0);
  std::vector<Complex> step(count);
  for (std::size_t j = 0; j < count; ++j) {
    for (int a = 0; a < d; ++a) unit[j * 3 + a] = positions[j * d + a] / extent[a];
    const double angle = -2.0 * kPi * unit[j * 3];
    step[j] = {std::cos(angle), std::sin(angle)};
  }
  std::vector<Complex> out(modes[0] * modes[1] * modes[2]);
  for (std::size_t i2 = 0; i2 < modes[2]; ++i2) {
    const double k2 = static_cast<double>(i2) - half[2];
    for (std::size_t i1 = 0; i1 < modes[1]; ++i1) {
      const double k1 = static_cast<double>(i1) - half[1];
      Complex* dst = out.data() + (i2 * modes[1] + i1) * modes[0];
      for (std::size_t j = 0; j < count; ++j) {
        // The row's first phase, reduced to one turn before the trigonometry for accuracy.
        double turns = -half[0] * unit[j * 3] + k1 * unit[j * 3 + 1] + k2 * unit[j * 3 + 2];
        turns -= std::floor(turns);
        const double angle = -2.0 * kPi * turns;
        Complex v{std::cos(angle), std::sin(angle)};
        const Complex s = step[j];
        for (std::size_t i0 = 0; i0 < modes[0]; ++i0) {
          dst[i0] += v;
          v = mul(v, s);
        }
      }
    }
  }
  return out;
}

}  // namespace pdsgen::analyze
