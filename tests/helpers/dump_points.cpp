// Writes one saturated pdsgen point set to stdout for helpers/check_maximal.py, optionally with
// one point left out (the checker's negative control).
//
// Usage: pdsgen_dump_points DIM periodic|bounded EXTENT... RADIUS SEED [DROP_INDEX]
// Output: a header line "DIM PERIODIC(0|1) EXTENT... RADIUS DROPPED_SLIVERS", then one point per
// line, every number with 17 significant digits so it reads back as the same double.
#include <pdsgen/error.h>
#include <pdsgen/sampler.h>

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s DIM periodic|bounded EXTENT... RADIUS SEED [DROP]\n", argv[0]);
    return 2;
  }
  pdsgen::SamplerParams p;
  p.dimension = std::atoi(argv[1]);
  const std::string boundary = argv[2];
  p.boundary = boundary == "bounded" ? pdsgen::Boundary::bounded : pdsgen::Boundary::periodic;
  const int needed = 3 + p.dimension + 2;
  if ((p.dimension != 2 && p.dimension != 3) || argc < needed || argc > needed + 1) {
    std::fprintf(stderr, "%s: bad arguments\n", argv[0]);
    return 2;
  }
  for (int a = 0; a < p.dimension; ++a) p.extent[a] = std::strtod(argv[3 + a], nullptr);
  p.radius = std::strtod(argv[3 + p.dimension], nullptr);
  p.seed = std::strtoull(argv[4 + p.dimension], nullptr, 10);
  const long drop = argc == needed + 1 ? std::atol(argv[needed]) : -1;

  pdsgen::SampleStats stats;
  pdsgen::PointSet set;
  try {
    set = pdsgen::sample(p, {&stats});
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n", argv[0], e.what());
    return 1;
  }
  std::printf("%d %d", p.dimension, p.boundary == pdsgen::Boundary::periodic ? 1 : 0);
  for (int a = 0; a < p.dimension; ++a) std::printf(" %.17g", p.extent[a]);
  std::printf(" %.17g %llu\n", p.radius, static_cast<unsigned long long>(stats.dropped_slivers));
  for (std::size_t i = 0; i < set.size(); ++i) {
    if (static_cast<long>(i) == drop) continue;
    for (int a = 0; a < p.dimension; ++a) {
      std::printf(a ? " %.17g" : "%.17g", set.point(i)[a]);
    }
    std::printf("\n");
  }
  return 0;
}
