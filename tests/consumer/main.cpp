// Samples a small periodic tile through the installed library (with a progress callback) and
// checks the minimum distance, rasterizes it with mask.h; prints the installed version.h's version
// (install_and_consume.cmake compares it with pdsgen's).
#include <pdsgen/error.h>
#include <pdsgen/mask.h>
#include <pdsgen/sampler.h>
#include <pdsgen/version.h>

#include <cstdio>
#include <cstring>
#include <string>

static_assert(PDSGEN_VERSION_MAJOR >= 0 && PDSGEN_VERSION_MINOR >= 0 && PDSGEN_VERSION_PATCH >= 0);

int main() {
  pdsgen::SamplerParams params;
  params.extent = {32.0, 24.0, 0.0};
  params.radius = 2.0;
  int reports = 0;
  const pdsgen::PointSet points = pdsgen::sample(params, {nullptr, [&](double) {
                                                            ++reports;
                                                            return true;
                                                          }});
  if (reports == 0 || pdsgen::rasterize_dots(points).size() != 32 * 24) {
    std::printf("no progress reported, or the dots image has the wrong size\n");
    return 1;
  }
  for (std::size_t i = 0; i < points.size(); ++i) {
    for (std::size_t j = i + 1; j < points.size(); ++j) {
      const double d2 = pdsgen::box_distance2(2, points.extent, points.boundary, points.point(i),
                                              points.point(j));
      if (d2 < params.radius * params.radius) {
        std::printf("points %zu and %zu are closer than the radius\n", i, j);
        return 1;
      }
    }
  }
  const std::string composed = std::to_string(PDSGEN_VERSION_MAJOR) + "." +
                               std::to_string(PDSGEN_VERSION_MINOR) + "." +
                               std::to_string(PDSGEN_VERSION_PATCH);
  if (composed != PDSGEN_VERSION_STRING) {
    std::printf("version.h: %s != %s\n", composed.c_str(), PDSGEN_VERSION_STRING);
    return 1;
  }
  std::printf("%zu points, coverage %.4f\nversion %s\n", points.size(), points.coverage(),
              PDSGEN_VERSION_STRING);
  return points.size() > 20 ? 0 : 1;
}
