// SVG plots and PNG pictures (plots.h). Numbers are formatted by fmt, independent of locale.
// The pictures of one call are written like pdsgen's outputs: staged beside their destinations
// and renamed into place together (pdsgen/io/staged_files.h), so a failure or an interrupt
// leaves no partial picture and existing ones unchanged.
#include "plots.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>

#include <fmt/format.h>
#include <pdsgen/error.h>

#include "images.h"
#include "pdsgen/io/staged_files.h"
#include "pdsgen/io/test_hold.h"
#include "pdsgen/io/text_file.h"

namespace pdsgen::analyze {
namespace {

// A "nice" tick step (1, 2 or 5 times a power of ten) giving about `target` ticks.
double nice_step(double range, int target) {
  const double raw = range / target;
  const double base = std::pow(10.0, std::floor(std::log10(raw)));
  for (const double m : {1.0, 2.0, 5.0, 10.0})
    if (m * base >= raw) return m * base;
  return 10 * base;
}

std::string escape(const std::string& s) {
  std::string out;
  for (const char c : s) {
    if (c == '<') {
      out += "&lt;";
    } else if (c == '>') {
      out += "&gt;";
    } else if (c == '&') {
      out += "&amp;";
    } else {
      out += c;
    }
  }
  return out;
}

// An 8-bit greyscale PNG, row 0 on top, staged.
void write_picture(io::StagedFiles& staging, const std::string& path, std::size_t width,
                   std::size_t height, const std::vector<std::uint8_t>& pixels) {
  io::test_hold("picture");
  write_staged_grey_image(staging.stage(path), path, static_cast<int>(width),
                          static_cast<int>(height), pixels);
}

std::string level_name(double level) {
  return fmt::format("{:.2f}", level);
}

}  // namespace

std::string svg_line_plot(const LinePlot& plot) {
  constexpr double kWidth = 640, kHeight = 400, kLeft = 70, kRight = 20, kTop = 40, kBottom = 55;
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;
  for (const Series& s : plot.series)
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
      x0 = std::min(x0, s.x[i]);
      x1 = std::max(x1, s.x[i]);
      y0 = std::min(y0, s.y[i]);
      y1 = std::max(y1, s.y[i]);
    }
  if (!std::isfinite(x0)) x0 = 0, x1 = 1, y0 = 0, y1 = 1;
  x0 = std::min(x0, 0.0);
  if (std::isfinite(plot.y_min)) y0 = plot.y_min;
  if (std::isfinite(plot.y_max)) y1 = plot.y_max;
  if (std::isfinite(plot.reference)) y1 = std::max(y1, plot.reference);
  if (x1 <= x0) x1 = x0 + 1;
  if (y1 <= y0) y1 = y0 + 1;
  const double xs = nice_step(x1 - x0, 8), ys = nice_step(y1 - y0, 6);
  x1 = std::ceil(x1 / xs - 1e-9) * xs;
  y1 = std::ceil(y1 / ys - 1e-9) * ys;
  const double pw = kWidth - kLeft - kRight, ph = kHeight - kTop - kBottom;
  auto px = [&](double x) { return kLeft + (x - x0) / (x1 - x0) * pw; };
  auto py = [&](double y) { return kTop + (1 - (std::clamp(y, y0, y1) - y0) / (y1 - y0)) * ph; };

  std::string svg = fmt::format(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{0}\" height=\"{1}\" viewBox=\"0 0 {0} "
      "{1}\" font-family=\"sans-serif\" font-size=\"12\">\n"
      "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
      "<text x=\"{2}\" y=\"22\" text-anchor=\"middle\" font-size=\"15\">{3}</text>\n",
      kWidth, kHeight, kLeft + pw / 2, escape(plot.title));
  // Grid, ticks and tick labels.
  for (double x = std::ceil(x0 / xs) * xs; x <= x1 + 1e-9 * xs; x += xs) {
    svg += fmt::format(
        "<line x1=\"{0:.1f}\" y1=\"{1}\" x2=\"{0:.1f}\" y2=\"{2}\" stroke=\"#e4e4e4\"/>\n"
        "<text x=\"{0:.1f}\" y=\"{3}\" text-anchor=\"middle\">{4:g}</text>\n",
        px(x), kTop, kTop + ph, kTop + ph + 16, std::abs(x) < 1e-12 * xs ? 0.0 : x);
  }
  for (double y = std::ceil(y0 / ys) * ys; y <= y1 + 1e-9 * ys; y += ys) {
    svg += fmt::format(
        "<line x1=\"{0}\" y1=\"{1:.1f}\" x2=\"{2}\" y2=\"{1:.1f}\" stroke=\"#e4e4e4\"/>\n"
        "<text x=\"{3}\" y=\"{4:.1f}\" text-anchor=\"end\">{5:g}</text>\n",
        kLeft, py(y), kLeft + pw, kLeft - 6, py(y) + 4, std::abs(y) < 1e-12 * ys ? 0.0 : y);
  }
  svg += fmt::format(
      "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"none\" stroke=\"black\"/>\n",
      kLeft, kTop, pw, ph);
  svg += fmt::format("<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">{}</text>\n", kLeft + pw / 2,
                     kHeight - 14, escape(plot.x_label));
  svg += fmt::format(
      "<text x=\"18\" y=\"{0}\" text-anchor=\"middle\" transform=\"rotate(-90 18 {0})\">{1}"
      "</text>\n",
      kTop + ph / 2, escape(plot.y_label));
  if (std::isfinite(plot.reference) && plot.reference >= y0 && plot.reference <= y1) {
    svg += fmt::format(
        "<line x1=\"{}\" y1=\"{:.1f}\" x2=\"{}\" y2=\"{:.1f}\" stroke=\"#888\" "
        "stroke-dasharray=\"6 3\"/>\n",
        kLeft, py(plot.reference), kLeft + pw, py(plot.reference));
  }
  // Curves, clipped to the frame.
  svg += fmt::format(
      "<clipPath id=\"frame\"><rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\"/></clipPath>\n",
      kLeft, kTop, pw, ph);
  for (const Series& s : plot.series) {
    std::string d;
    bool pen = false;
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) {
        pen = false;
        continue;
      }
      d += fmt::format("{}{:.1f},{:.1f}", pen ? " L" : " M", px(s.x[i]), py(s.y[i]));
      pen = true;
    }
    svg += fmt::format(
        "<path d=\"{}\" fill=\"none\" stroke=\"{}\" stroke-width=\"1.5\" "
        "clip-path=\"url(#frame)\"/>\n",
        d, s.color);
  }
  // Legend, top right.
  double ly = kTop + 16;
  for (const Series& s : plot.series) {
    if (s.label.empty()) continue;
    svg += fmt::format(
        "<line x1=\"{0}\" y1=\"{1}\" x2=\"{2}\" y2=\"{1}\" stroke=\"{3}\" stroke-width=\"2\"/>\n"
        "<text x=\"{4}\" y=\"{5}\" text-anchor=\"end\">{6}</text>\n",
        kLeft + pw - 30, ly, kLeft + pw - 8, s.color, kLeft + pw - 36, ly + 4, escape(s.label));
    ly += 18;
  }
  svg += "</svg>\n";
  return svg;
}

std::vector<std::uint8_t> periodogram_picture(const std::vector<double>& p, std::size_t width,
                                              std::size_t height, std::size_t max_side,
                                              std::size_t* out_width, std::size_t* out_height) {
  const std::size_t block =
      std::max<std::size_t>(1, (std::max(width, height) + max_side - 1) / max_side);
  const std::size_t w = width / block, h = height / block;
  std::vector<std::uint8_t> out(w * h);
  for (std::size_t y = 0; y < h; ++y)
    for (std::size_t x = 0; x < w; ++x) {
      double sum = 0;
      for (std::size_t by = 0; by < block; ++by)
        for (std::size_t bx = 0; bx < block; ++bx)
          sum += p[(y * block + by) * width + x * block + bx];
      const double v = std::clamp(sum / static_cast<double>(block * block) / 2.0, 0.0, 1.0);
      // Frequency y grows upwards in the picture.
      out[(h - 1 - y) * w + x] = static_cast<std::uint8_t>(std::lround(255.0 * v));
    }
  *out_width = w;
  *out_height = h;
  return out;
}

std::vector<std::string> write_point_plots(const std::string& dir, const PointMetrics& m,
                                           const std::string& title) {
  std::filesystem::create_directories(dir);
  io::StagedFiles staging;
  std::vector<std::string> written;
  const std::size_t w = 2 * static_cast<std::size_t>(m.half_modes[0]) + 1;
  const std::size_t h = 2 * static_cast<std::size_t>(m.half_modes[1]) + 1;
  // The k_z = 0 plane of a 3D periodogram is the middle one.
  const std::size_t plane = m.dimension == 3 ? static_cast<std::size_t>(m.half_modes[2]) : 0;
  const std::vector<double> slice(m.periodogram.begin() + plane * w * h,
                                  m.periodogram.begin() + (plane + 1) * w * h);
  std::size_t pw = 0, ph = 0;
  const auto picture = periodogram_picture(slice, w, h, 1024, &pw, &ph);
  const std::string png = dir + "/periodogram.png";
  write_picture(staging, png, pw, ph, picture);
  written.push_back(png);

  LinePlot spectrum;
  spectrum.title = fmt::format("Radial power spectrum: {}", title);
  spectrum.x_label = fmt::format("frequency f * R  (R = {:g}; cycles per R)", m.radius);
  spectrum.y_label = "power P(f)";
  Series s{"periodogram, radial mean", {}, {}};
  for (std::size_t i = 0; i < m.spectrum_frequency.size(); ++i) {
    s.x.push_back(m.spectrum_frequency[i] * m.radius);
    s.y.push_back(m.spectrum_power[i]);
  }
  spectrum.series.push_back(std::move(s));
  spectrum.y_max = std::max(2.0, std::min(4.0, m.spectrum_peak * 1.05));
  written.push_back(dir + "/radial_spectrum.svg");
  io::write_staged_text(staging, written.back(), svg_line_plot(spectrum));

  LinePlot pair;
  pair.title = fmt::format("Pair correlation: {}", title);
  pair.x_label = fmt::format("distance r / R  (R = {:g})", m.radius);
  pair.y_label = "g(r)";
  Series g{"g(r)", {}, {}};
  for (std::size_t i = 0; i < m.pair_r.size(); ++i) {
    g.x.push_back(m.pair_r[i] / m.radius);
    g.y.push_back(m.pair_g[i]);
  }
  double g_max = 0;
  for (const double v : m.pair_g)
    if (std::isfinite(v)) g_max = std::max(g_max, v);
  pair.series.push_back(std::move(g));
  // Room for the RSA divergence just above R (g ~ 5 at 1.01 R), not for noise spikes.
  pair.y_max = std::clamp(1.05 * g_max, 2.0, 8.0);
  written.push_back(dir + "/pair_correlation.svg");
  io::write_staged_text(staging, written.back(), svg_line_plot(pair));
  staging.commit();
  return written;
}

std::vector<std::string> write_mask_plots(const std::string& dir, const MaskMetrics& m) {
  std::filesystem::create_directories(dir);
  io::StagedFiles staging;
  std::vector<std::string> written;
  const std::size_t w = m.size[0], h = m.size[1];
  for (const MaskLevel& level : m.levels) {
    if (level.pattern.size() != w * h) continue;
    std::vector<std::uint8_t> pattern(w * h);
    for (std::size_t i = 0; i < w * h; ++i) pattern[i] = level.pattern[i] ? 0 : 255;  // on = black
    const std::string base = dir + "/level_" + level_name(level.level);
    write_picture(staging, base + "_pattern.png", w, h, pattern);
    written.push_back(base + "_pattern.png");
    std::vector<double> p(level.periodogram.begin(), level.periodogram.end());
    std::size_t pw = 0, ph = 0;
    const auto picture = periodogram_picture(p, w, h, 1024, &pw, &ph);
    write_picture(staging, base + "_periodogram.png", pw, ph, picture);
    written.push_back(base + "_periodogram.png");
  }
  staging.commit();
  return written;
}

}  // namespace pdsgen::analyze
