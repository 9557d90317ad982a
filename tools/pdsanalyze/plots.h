// Pictures for people: SVG line plots with axes, ticks and labels, and greyscale PNGs of
// periodograms and thresholded patterns (through the image module, images.h). Each call writes its
// pictures together: all of them or, on failure or interrupt, none (existing ones stay as they
// were).
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "metrics_mask.h"
#include "metrics_points.h"

namespace pdsgen::analyze {

struct Series {
  std::string label;
  std::vector<double> x, y;  // NaN values break the line
  std::string color = "#1f4e9c";
};

struct LinePlot {
  std::string title, x_label, y_label;
  std::vector<Series> series;
  double reference = 1.0;  // dashed horizontal line (NaN for none)
  double y_min = 0.0;      // NaN: from the data
  double y_max = std::numeric_limits<double>::quiet_NaN();
};

// A self-contained SVG document.
std::string svg_line_plot(const LinePlot& plot);

// Writes DIR/periodogram.png (2D; the k_z = 0 plane in 3D), DIR/radial_spectrum.svg and
// DIR/pair_correlation.svg; returns the paths written. Creates DIR if needed.
std::vector<std::string> write_point_plots(const std::string& dir, const PointMetrics& m,
                                           const std::string& title);

// Writes DIR/level_<f>_pattern.png and DIR/level_<f>_periodogram.png for every level (needs
// MaskOptions::keep_images).
std::vector<std::string> write_mask_plots(const std::string& dir, const MaskMetrics& m);

// Greyscale of a periodogram: P = 0 black, P >= 2 white (white noise is mid-grey), reduced by
// block averaging to at most `max_side` pixels per side.
std::vector<std::uint8_t> periodogram_picture(const std::vector<double>& p, std::size_t width,
                                              std::size_t height, std::size_t max_side,
                                              std::size_t* out_width, std::size_t* out_height);

}  // namespace pdsgen::analyze
