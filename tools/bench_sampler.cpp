// pdsgen_bench: speed and memory of pdsgen::sample() next to a Bridson baseline (k = 30, same
// periodic box, same RNG, one thread; tools/bridson_baseline.h), printed as one markdown table.
// Performance goals live here, not in the tests: nothing in this program asserts on time.
//
// Cases: 2D at about 1e4, 1e5, 1e6, 1e7 points and 3D at about 1e4, 1e5, 1e6, with R = 1 and a
// square / cubic periodic box of side L = (N * v / theta_J)^(1/d), v the volume of a ball of
// radius R/2 (theta_J = 0.547070 in 2D, 0.38413 in 3D), so pdsgen's saturated set has about N
// points. Columns, per method and case:
//   points       points returned;
//   CPU s        CLOCK_PROCESS_CPUTIME_ID around the sampling call alone (the program has one
//                thread, so this is that thread's time, immune to other load on the machine);
//   M pts/CPU-s  points / CPU s / 1e6;
//   peak B/pt    the highest number of heap bytes live during the call, above what was live
//                before it, divided by the points; counted by the operator new/delete
//                replacements below, so it includes the returned points (pdsgen also returns a
//                time per point, (d + 1) doubles against the baseline's d) and excludes
//                malloc/mmap made outside operator new (the sampler makes none today);
//   darts/pt     pdsgen: SampleStats::darts / points; baseline: annulus candidates tested
//                against the grid / points;
//   splits/pt    pdsgen: SampleStats::splits / points;
//   clashes/visit  pdsgen: visits put off because a neighbour was being visited by another
//                thread, per visit (SampleStats::clashes / visits): the cost of sharing;
//   deferred/cell  pdsgen: cells whose walk was put off to spare another thread's private
//                cells, finished later with claims (SampleStats::deferred / cells);
//   N/N_sat      coverage theta / theta_J: 1 for an exact saturated set, about 0.9 for Bridson
//                (with --ratio: against the map's mean density, so only about 1).
//
// Variable density (--ratio Q, pdsgen only): a smooth periodic density map, 64 (2D) or 32 (3D)
// texels per axis, w = Q^(d s) with s = 1/2 + 1/2 prod_a cos(2 pi x_a / L), so the radius runs
// from R / Q to R (SpacingMap; the grid is sized for R), and the box is grown by the map's mean
// density so that the set again has about N points: compare a row per point with the uniform
// row of the same N. Q = 1 is the uniform run (a constant map samples with the uniform engine).
//   build-bench/tools/pdsgen_bench --case 2d:1e5 --only pdsgen --ratio 4
//
// Recipes (build dir build-bench, from the repository root):
//   cmake -S . -B build-bench -DCMAKE_BUILD_TYPE=Release && cmake --build build-bench
//       --target pdsgen_bench
//   build-bench/tools/pdsgen_bench                       # the full table (3D 1e6 takes a while)
//   build-bench/tools/pdsgen_bench --quick               # 1e4 and 1e5 only: a smoke test
//   build-bench/tools/pdsgen_bench --max-2d 1e6 --max-3d 1e5 --check
//   build-bench/tools/pdsgen_bench --case 2d:1e6 --only baseline
// Instructions per point (callgrind; use a case small enough to finish under valgrind's ~50x
// slowdown). --toggle-collect limits the count to the sampling call, so the benchmark's own
// setup is not in it; the total "Ir" that callgrind prints at exit (also the "summary:" line of
// the callgrind.out file) divided by the table's "points" is the instruction count per point:
//   valgrind --tool=callgrind --callgrind-out-file=cg.2d '--toggle-collect=pdsgen::sample(*'
//       build-bench/tools/pdsgen_bench --case 2d:1e5 --only pdsgen
//   valgrind --tool=callgrind --callgrind-out-file=cg.3d '--toggle-collect=pdsgen::sample(*'
//       build-bench/tools/pdsgen_bench --case 3d:1e4 --only pdsgen
// (each command on one line; the line breaks here only keep the comment narrow).
//   callgrind_annotate cg.2d | head -30                  # where the instructions go
// For the baseline use '--toggle-collect=pdsgen::bench::bridson_sample(*' and --only baseline.
//
// Peers. thinks/tph_poisson (one C header, MIT; v0.4) is the Poisson-disk library C and C++
// users usually pick. It is not part of this repository: fetch a copy yourself, outside the
// checkout, and point the benchmark at the directory that holds thinks/tph_poisson.h:
//   cmake -S . -B build-bench -DPDSGEN_BENCH_TPH_POISSON=/path/to/tph_poisson/include
//   cmake --build build-bench --target pdsgen_bench
//   build-bench/tools/pdsgen_bench --peers --max-3d 1e6
// Its row uses its defaults (float coordinates, 30 attempts, a plain box: it has no periodic
// mode), its peak is what it allocates through its allocator interface, and it reports no
// count of darts ('-': 30 is only its limit of attempts per active point). Instructions per point:
//   valgrind --tool=callgrind '--toggle-collect=tph_poisson_create' build-bench/tools/pdsgen_bench
//       --case 2d:1e5 --only tph
#include <pdsgen/constants.h>
#include <pdsgen/error.h>
#include <pdsgen/sampler.h>

#include <time.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <memory>
#include <new>
#include <string>
#include <vector>

#include "bridson_baseline.h"
#include "counting_new.h"
#ifdef PDSGEN_BENCH_HAVE_TPH
#include "bench_peer_tph.h"
#endif

// ---------------------------------------------------------------------------------------------
namespace {

constexpr double kSaturation2d = pdsgen::kSaturationCoverage2d;
constexpr double kSaturation3d = pdsgen::kSaturationCoverage3d;
constexpr double kRadius = 1.0;

double wall_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

constexpr double kPi = 3.14159265358979323846;

double cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

struct Case {
  int dimension = 2;
  double nominal = 0.0;  // points wanted at saturation; sets the box side
};

struct Options {
  std::vector<Case> cases;  // from --case; empty: the standard list
  double max_2d = 1e7;
  double max_3d = 1e6;
  bool run_pdsgen = true;
  bool run_baseline = true;
  bool run_tph = false;  // --peers, or --only tph
  bool check = false;
  std::uint64_t seed = 1;
  std::vector<unsigned> threads{1};  // pdsgen's thread counts, one row each
  double ratio = 1;                  // --ratio: largest / smallest radius of the map
};

struct Row {
  std::string method;
  int dimension = 2;
  double side = 0.0;
  std::size_t points = 0;
  double seconds = 0.0;
  double wall = 0.0;
  std::size_t peak_bytes = 0;
  double darts = -1.0;     // < 0: not measured
  double clashes = -1.0;   // pdsgen: visits put off / visits, < 0: not applicable
  double deferred = -1.0;  // pdsgen: cells deferred / cells, < 0: not applicable
  double splits = -1.0;    // < 0: not applicable
  double density = 1.0;    // mean density of the map (1 without one)
};

double saturation(int dimension) {
  return dimension == 2 ? kSaturation2d : kSaturation3d;
}

// The --ratio map (see the header) and its mean density.
std::shared_ptr<pdsgen::SpacingMap> ratio_map(int dimension, double ratio, double* mean) {
  auto map = std::make_shared<pdsgen::SpacingMap>();
  const std::size_t n = dimension == 2 ? 64 : 32;
  map->size = {n, n, dimension == 3 ? n : 0};
  double sum = 0;
  for (std::size_t z = 0; z < (dimension == 3 ? n : 1); ++z) {
    for (std::size_t y = 0; y < n; ++y) {
      for (std::size_t x = 0; x < n; ++x) {
        const std::size_t k[3] = {x, y, z};
        double s = 1;
        for (int a = 0; a < dimension; ++a) s *= std::cos(2 * kPi * (k[a] + 0.5) / n);
        const auto w = static_cast<float>(std::pow(ratio, dimension * (0.5 + 0.5 * s)));
        map->values.push_back(w);
        sum += w;
      }
    }
  }
  *mean = sum / static_cast<double>(map->values.size());
  return map;
}

double box_side(const Case& c, double density = 1.0) {
  const double v = pdsgen::ball_volume(c.dimension, kRadius / 2.0);
  return std::pow(c.nominal * v / saturation(c.dimension) / density, 1.0 / c.dimension);
}

void print_header() {
  std::printf(
      "| method | dim | box side | points | CPU s | M pts/CPU-s | wall s | peak B/pt | darts/pt | "
      "splits/pt | clashes/visit | deferred/cell | N/N_sat |\n");
  std::printf("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
  std::fflush(stdout);
}

void print_row(const Row& r) {
  const double n = static_cast<double>(r.points);
  const double v = pdsgen::ball_volume(r.dimension, kRadius / 2.0);
  const double theta = n * v / std::pow(r.side, r.dimension) / r.density;
  char darts[32] = "-", splits[32] = "-", clashes[32] = "-", deferred[32] = "-";
  if (r.clashes >= 0.0) std::snprintf(clashes, sizeof clashes, "%.2g", r.clashes);
  if (r.deferred >= 0.0) std::snprintf(deferred, sizeof deferred, "%.2g", r.deferred);
  if (r.darts >= 0.0) std::snprintf(darts, sizeof darts, "%.2f", r.darts / n);
  if (r.splits >= 0.0) std::snprintf(splits, sizeof splits, "%.2f", r.splits / n);
  std::printf("| %s | %dD | %.2f | %zu | %.3f | %.3f | %.3f | %.1f | %s | %s | %s | %s | %.4f |\n",
              r.method.c_str(), r.dimension, r.side, r.points, r.seconds, n / r.seconds / 1e6,
              r.wall, static_cast<double>(r.peak_bytes) / n, darts, splits, clashes, deferred,
              theta / saturation(r.dimension));
  std::fflush(stdout);
}

// Independent check of the minimum distance (outside the timed region): buckets of side >= R,
// each point against the 3^d neighbouring buckets, with the library's torus distance.
bool min_distance_holds(int dimension, double side, const std::vector<double>& pos,
                        pdsgen::Boundary boundary) {
  const std::size_t count = pos.size() / dimension;
  const int n = static_cast<int>(std::floor(side / kRadius));
  if (n < 3) return true;  // never for the benchmark's boxes; an all-pairs test would do
  const std::array<double, 3> extent{side, side, side};
  auto bucket = [&](const double* p, int a) {
    return std::min(static_cast<int>(p[a] / side * n), n - 1);
  };
  std::size_t buckets = 1;
  for (int a = 0; a < dimension; ++a) buckets *= static_cast<std::size_t>(n);
  std::vector<std::uint32_t> start(buckets + 1, 0), order(count);
  auto index = [&](const int* b) {
    std::size_t i = 0;
    for (int a = dimension - 1; a >= 0; --a) i = i * n + static_cast<std::size_t>(b[a]);
    return i;
  };
  for (std::size_t i = 0; i < count; ++i) {
    int b[3] = {0, 0, 0};
    for (int a = 0; a < dimension; ++a) b[a] = bucket(&pos[i * dimension], a);
    ++start[index(b) + 1];
  }
  for (std::size_t i = 0; i < buckets; ++i) start[i + 1] += start[i];
  std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
  for (std::size_t i = 0; i < count; ++i) {
    int b[3] = {0, 0, 0};
    for (int a = 0; a < dimension; ++a) b[a] = bucket(&pos[i * dimension], a);
    order[fill[index(b)]++] = static_cast<std::uint32_t>(i);
  }
  const double r2 = kRadius * kRadius;
  for (std::size_t i = 0; i < count; ++i) {
    const double* p = &pos[i * dimension];
    int b[3] = {0, 0, 0};
    for (int a = 0; a < dimension; ++a) b[a] = bucket(p, a);
    const int reach_z = dimension == 3 ? 1 : 0;
    for (int dz = -reach_z; dz <= reach_z; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int d[3] = {dx, dy, dz};
          int nb[3] = {0, 0, 0};
          bool outside = false;
          for (int a = 0; a < dimension; ++a) {
            nb[a] = (b[a] + d[a] + n) % n;
            outside = outside || nb[a] != b[a] + d[a];
          }
          if (outside && boundary == pdsgen::Boundary::bounded) continue;
          const std::size_t k = index(nb);
          for (std::uint32_t s = start[k]; s < start[k + 1]; ++s) {
            const std::uint32_t j = order[s];
            if (j == i) continue;
            if (pdsgen::box_distance2(dimension, extent, boundary, p,
                                      &pos[std::size_t{j} * dimension]) < r2)
              return false;
          }
        }
  }
  return true;
}

enum class Method { pdsgen, baseline, tph };

// Runs one method on one case; false if it failed (reported on stderr).
bool run_one(const Options& opt, const Case& c, Method method, unsigned threads = 1) {
  Row row;
  std::shared_ptr<pdsgen::SpacingMap> map;
  if (method == Method::pdsgen && opt.ratio != 1)
    map = ratio_map(c.dimension, opt.ratio, &row.density);
  const double side = box_side(c, row.density);
  row.method = method == Method::pdsgen     ? "pdsgen"
               : method == Method::baseline ? "bridson k=30"
                                            : "tph_poisson 0.4";
  if (method == Method::pdsgen && opt.threads != std::vector<unsigned>{1}) {
    row.method += ", " + std::to_string(threads) + " thr";
  }
  if (map) {
    char ratio[32];
    std::snprintf(ratio, sizeof ratio, ", ratio %g", opt.ratio);
    row.method += ratio;
  }
  row.dimension = c.dimension;
  row.side = side;
  std::vector<double> positions;
  try {
    const std::size_t before = pdsgen::test::heap_live();
    pdsgen::test::reset_heap_peak();
    const double wall0 = wall_seconds();
    if (method == Method::pdsgen) {
      pdsgen::SamplerParams params;
      params.dimension = c.dimension;
      params.extent = {side, side, side};
      params.radius = kRadius;
      params.seed = opt.seed;
      params.threads = threads;
      params.spacing = map;
      pdsgen::SampleStats stats;
      const double t0 = cpu_seconds();
      pdsgen::PointSet set = pdsgen::sample(params, {&stats});
      row.seconds = cpu_seconds() - t0;
      row.wall = wall_seconds() - wall0;
      row.peak_bytes = pdsgen::test::heap_peak() - before;
      row.points = set.size();
      row.darts = static_cast<double>(stats.darts);
      row.splits = static_cast<double>(stats.splits);
      row.clashes = static_cast<double>(stats.clashes) / static_cast<double>(stats.visits);
      row.deferred = static_cast<double>(stats.deferred) / static_cast<double>(stats.cells);
      if (opt.check) positions = std::move(set.positions);
    } else if (method == Method::tph) {
#ifdef PDSGEN_BENCH_HAVE_TPH
      const double t0 = cpu_seconds();
      pdsgen::bench::TphResult result =
          pdsgen::bench::tph_sample(c.dimension, side, kRadius, opt.seed);
      row.seconds = cpu_seconds() - t0;
      row.wall = wall_seconds() - wall0;
      // Its own allocations (through its allocator) plus the doubles this adapter copies out.
      row.peak_bytes = result.peak_bytes;
      row.points = result.positions.size() / c.dimension;
      if (opt.check) positions = std::move(result.positions);
#endif
    } else {
      pdsgen::bench::BridsonParams params;
      params.dimension = c.dimension;
      params.extent = {side, side, side};
      params.radius = kRadius;
      params.seed = opt.seed;
      pdsgen::bench::BridsonStats stats;
      const double t0 = cpu_seconds();
      std::vector<double> pos = pdsgen::bench::bridson_sample(params, &stats);
      row.seconds = cpu_seconds() - t0;
      row.wall = wall_seconds() - wall0;
      row.peak_bytes = pdsgen::test::heap_peak() - before;
      row.points = pos.size() / c.dimension;
      row.darts = static_cast<double>(stats.candidates_tested);
      if (opt.check) positions = std::move(pos);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pdsgen_bench: %s, %dD, %g points: %s\n", row.method.c_str(), c.dimension,
                 c.nominal, e.what());
    return false;
  }
  print_row(row);
  const pdsgen::Boundary boundary =
      method == Method::tph ? pdsgen::Boundary::bounded : pdsgen::Boundary::periodic;
  if (opt.check && !map && !min_distance_holds(c.dimension, side, positions, boundary)) {
    std::fprintf(stderr, "pdsgen_bench: %s, %dD, %g points: two points closer than R\n",
                 row.method.c_str(), c.dimension, c.nominal);
    return false;
  }
  return true;
}

const char* kUsage =
    "usage: pdsgen_bench [--quick] [--max-2d N] [--max-3d N] [--case 2d:1e6 ...]\n"
    "                    [--only pdsgen|baseline|tph] [--peers] [--seed S] [--check]\n"
    "                    [--threads 1,2,...] [--ratio Q]\n"
    "  --quick         only the 1e4 and 1e5 cases (a smoke test, a few seconds)\n"
    "  --max-2d N      skip 2D cases above N points (default 1e7)\n"
    "  --max-3d N      skip 3D cases above N points (default 1e6)\n"
    "  --case DIM:N    run this case only (repeatable), e.g. 2d:1e6 or 3d:2e5\n"
    "  --only M        run one method: pdsgen, baseline (Bridson, k = 30) or tph\n"
    "  --peers         also run thinks/tph_poisson (needs -DPDSGEN_BENCH_TPH_POISSON=DIR)\n"
    "  --seed S        seed of both methods (default 1)\n"
    "  --check         verify the minimum distance of every output (untimed)\n"
    "  --threads LIST  pdsgen's thread counts, a row each (default 1); CPU s is all threads'\n"
    "                  time, wall s the elapsed time\n"
    "  --ratio Q       pdsgen with a smooth density map whose radius runs from R / Q to R\n"
    "                  (about N points again; --check then skips its distance test)\n";

bool parse_count(const char* text, double* out) {
  char* end = nullptr;
  const double v = std::strtod(text, &end);
  if (end == text || *end != '\0' || !(v >= 1.0) || !(v <= 1e10)) return false;
  *out = v;
  return true;
}

// Returns 0 on success, else the exit status for a usage error (2).
int parse(int argc, char** argv, Options* opt) {
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    auto value = [&]() -> const char* { return i + 1 < argc ? argv[++i] : nullptr; };
    auto bad = [&](const char* why) {
      std::fprintf(stderr, "pdsgen_bench: %s: %s\n%s", arg.c_str(), why, kUsage);
      return 2;
    };
    if (arg == "--help" || arg == "-h") {
      std::fputs(kUsage, stdout);
      std::exit(0);
    } else if (arg == "--quick") {
      opt->max_2d = std::min(opt->max_2d, 1e5);
      opt->max_3d = std::min(opt->max_3d, 1e5);
    } else if (arg == "--max-2d" || arg == "--max-3d") {
      const char* v = value();
      double n = 0.0;
      if (!v || !parse_count(v, &n)) return bad("needs a point count such as 1e6");
      (arg == "--max-2d" ? opt->max_2d : opt->max_3d) = n;
    } else if (arg == "--case") {
      const char* v = value();
      Case c;
      if (!v || (std::strncmp(v, "2d:", 3) != 0 && std::strncmp(v, "3d:", 3) != 0) ||
          !parse_count(v + 3, &c.nominal))
        return bad("needs 2d:N or 3d:N, e.g. 2d:1e6");
      c.dimension = v[0] - '0';
      opt->cases.push_back(c);
    } else if (arg == "--only") {
      const char* v = value();
      const std::string m = v ? v : "";
      if (m != "pdsgen" && m != "baseline" && m != "tph") {
        return bad("needs pdsgen, baseline or tph");
      }
      opt->run_pdsgen = m == "pdsgen";
      opt->run_baseline = m == "baseline";
      opt->run_tph = m == "tph";
    } else if (arg == "--peers") {
      opt->run_tph = true;
    } else if (arg == "--seed") {
      const char* v = value();
      char* end = nullptr;
      if (!v || *v == '-') return bad("needs an unsigned integer");
      opt->seed = std::strtoull(v, &end, 0);
      if (*end != '\0') return bad("needs an unsigned integer");
    } else if (arg == "--check") {
      opt->check = true;
    } else if (arg == "--ratio") {
      const char* v = value();
      char* end = nullptr;
      opt->ratio = v ? std::strtod(v, &end) : 0;
      if (!v || *end != '\0' || !(opt->ratio >= 1 && opt->ratio <= 64)) {
        return bad("needs a ratio from 1 to 64");
      }
    } else if (arg == "--threads") {
      const char* v = value();
      opt->threads.clear();
      for (const char* p = v; p && *p;) {
        char* end = nullptr;
        const unsigned long n = std::strtoul(p, &end, 10);
        if (end == p || n < 1 || n > 1024) return bad("needs thread counts such as 1,2");
        opt->threads.push_back(static_cast<unsigned>(n));
        p = *end == ',' ? end + 1 : end;
        if (*end != ',' && *end != '\0') return bad("needs thread counts such as 1,2");
      }
      if (opt->threads.empty()) return bad("needs thread counts such as 1,2");
    } else {
      return bad("unknown option");
    }
  }
#ifndef PDSGEN_BENCH_HAVE_TPH
  if (opt->run_tph) {
    std::fprintf(stderr,
                 "pdsgen_bench: built without tph_poisson; configure with "
                 "-DPDSGEN_BENCH_TPH_POISSON=DIR (see the comment at the top of "
                 "tools/bench_sampler.cpp)\n");
    return 2;
  }
#endif
  if (opt->cases.empty()) {
    for (double n : {1e4, 1e5, 1e6, 1e7})
      if (n <= opt->max_2d) opt->cases.push_back({2, n});
    for (double n : {1e4, 1e5, 1e6})
      if (n <= opt->max_3d) opt->cases.push_back({3, n});
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Options opt;
  if (const int status = parse(argc, argv, &opt)) return status;
  std::printf(
      "pdsgen_bench: R = %g, periodic square/cubic box sized for the nominal count at "
      "saturation, seed %llu, CPU time (all threads) and wall time of the sampling call, peak = "
      "heap bytes via operator new\n\n",
      kRadius, static_cast<unsigned long long>(opt.seed));
  print_header();
  bool ok = true;
  for (const Case& c : opt.cases) {
    if (opt.run_pdsgen) {
      for (unsigned threads : opt.threads) ok = run_one(opt, c, Method::pdsgen, threads) && ok;
    }
    if (opt.run_baseline) ok = run_one(opt, c, Method::baseline) && ok;
    if (opt.run_tph) ok = run_one(opt, c, Method::tph) && ok;
  }
  return ok ? 0 : 1;
}
