// JSON and text reports (report.h). Scalars use fmt's shortest round-trip form, arrays six
// significant digits; NaN and infinities (a figure that does not exist) are JSON null; strings
// go through io::json_string (nlohmann's serializer).
#include "report.h"

#include <cmath>

#include <fmt/format.h>

#include "pdsgen/io/json.h"

namespace pdsgen::analyze {
namespace {

std::string number(double v) {
  return std::isfinite(v) ? fmt::format("{}", v) : "null";
}

std::string array(const std::vector<double>& v) {
  std::string out = "[";
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (i) out += ",";
    out += std::isfinite(v[i]) ? fmt::format("{:.6g}", v[i]) : "null";
  }
  return out + "]";
}

std::string boolean(bool b) {
  return b ? "true" : "false";
}

}  // namespace

std::string points_json(const PointMetrics& m) {
  std::string o = "{\n";
  auto add = [&](const char* key, const std::string& value, bool last = false) {
    o += fmt::format("  \"{}\": {}{}\n", key, value, last ? "" : ",");
  };
  add("points", fmt::format("{}", m.points));
  add("radius", number(m.radius));
  add("min_distance", number(m.min_distance));
  add("close_pairs", fmt::format("{}", m.close_pairs));
  add("coverage", number(m.coverage));
  add("coverage_vs_saturation", number(m.coverage_vs_saturation));
  add("maximal", boolean(m.maximal));
  add("largest_empty_ball", number(m.largest_empty_ball));
  add("normalized_radius", number(m.normalized_radius));
  add("spectrum_low", number(m.spectrum_low));
  add("spectrum_peak", number(m.spectrum_peak));
  add("spectrum_peak_frequency", number(m.spectrum_peak_frequency));
  add("effective_nyquist", number(m.effective_nyquist));
  add("oscillations", number(m.oscillations));
  add("anisotropy", number(m.anisotropy));
  add("spectrum_method", io::json_string(m.spectrum_method));
  add("spectrum", fmt::format("{{\"frequency\": {}, \"power\": {}}}", array(m.spectrum_frequency),
                              array(m.spectrum_power)));
  add("pair_correlation", fmt::format("{{\"r\": {}, \"g\": {}}}", array(m.pair_r), array(m.pair_g)),
      true);
  return o + "}\n";
}

std::string points_text(const PointMetrics& m) {
  std::string o;
  auto line = [&](const char* key, const std::string& value, const char* note = "") {
    o += fmt::format("{:<26}{}{}\n", key, value, note);
  };
  line("points", fmt::format("{}", m.points));
  line("radius", number(m.radius), "  (R)");
  line("min_distance", number(m.min_distance));
  line("close_pairs", fmt::format("{}", m.close_pairs), "  (pairs closer than R)");
  line("coverage", number(m.coverage));
  line("coverage_vs_saturation", number(m.coverage_vs_saturation));
  line("maximal", boolean(m.maximal));
  line("largest_empty_ball", number(m.largest_empty_ball));
  line("normalized_radius", number(m.normalized_radius));
  line("spectrum_low", number(m.spectrum_low), "  (mean P, 0 < f < 0.25/R)");
  line("spectrum_peak", number(m.spectrum_peak));
  line("spectrum_peak_frequency", number(m.spectrum_peak_frequency), "  (cycles per unit)");
  line("effective_nyquist", number(m.effective_nyquist));
  line("oscillations", number(m.oscillations));
  line("anisotropy", number(m.anisotropy), "  (dB)");
  line("spectrum_method", m.spectrum_method);
  return o;
}

std::string mask_json(const MaskMetrics& m) {
  std::string o = fmt::format(
      "{{\n  \"width\": {},\n  \"height\": {},\n  \"depth\": {},\n  \"permutation\": {},\n"
      "  \"flat\": {},\n  \"grey_low_band\": {},\n  \"checkerboard\": {},\n  \"levels\": [\n",
      m.size[0], m.size[1], m.size[2], boolean(m.permutation), number(m.flat),
      number(m.grey_low_band), number(m.checkerboard));
  for (std::size_t i = 0; i < m.levels.size(); ++i) {
    const MaskLevel& l = m.levels[i];
    o += fmt::format(
        "    {{\"level\": {}, \"fraction\": {}, \"LF\": {}, \"LF_half\": {}, \"vc_energy\": {}, "
        "\"adjacent_fraction\": {}, \"touching\": {}, \"ring_peak\": {}, "
        "\"ring_peak_frequency\": {}, \"rho_p01\": {}, \"seam\": {}}}{}\n",
        number(l.level), number(l.fraction), number(l.lf), number(l.lf_half), number(l.vc_energy),
        number(l.adjacent_fraction), number(l.touching), number(l.ring_peak),
        number(l.ring_peak_frequency), number(l.rho_p01), number(l.seam),
        i + 1 < m.levels.size() ? "," : "");
  }
  return o + "  ]\n}\n";
}

std::string mask_text(const MaskMetrics& m) {
  std::string o = fmt::format(
      "size           {}x{}{}\npermutation    {}\nflat           {}\n"
      "grey_low_band  {}  (mean P of the values, 0 < |k| < 1/8)\n"
      "checkerboard   {}  (2x2 windows at f = 0.5)\n",
      m.size[0], m.size[1], m.size[2] > 1 ? fmt::format("x{}", m.size[2]) : "",
      boolean(m.permutation), number(m.flat), number(m.grey_low_band), number(m.checkerboard));
  o += fmt::format("{:>7} {:>9} {:>8} {:>8} {:>9} {:>9} {:>9} {:>9} {:>9} {:>8} {:>7}\n", "level",
                   "fraction", "LF", "LF_half", "vc_energy", "adjacent", "touching", "ring_peak",
                   "at_freq", "rho_p01", "seam");
  for (const MaskLevel& l : m.levels)
    o += fmt::format(
        "{:>7.3f} {:>9.5f} {:>8.4f} {:>8.4f} {:>9.4f} {:>9.4f} {:>9.4f} {:>9.4f} {:>9.4f} {:>8.4f} "
        "{:>7.3f}\n",
        l.level, l.fraction, l.lf, l.lf_half, l.vc_energy, l.adjacent_fraction, l.touching,
        l.ring_peak, l.ring_peak_frequency, l.rho_p01, l.seam);
  return o;
}

}  // namespace pdsgen::analyze
