// pdsgen_bench_masks: CPU seconds of pdsgen::threshold_mask() next to a textbook
// void-and-cluster (tools/void_and_cluster_reference.h: full toroidal Gaussian, sigma 1.5,
// O(N^2)), one thread, and the quality table of both, measured with pdsanalyze's mask metrics
// (tools/pdsanalyze/metrics_mask.h) on 8- and 16-bit masks over seeds 1-4, printed as markdown
// tables. Nothing here asserts on time or quality.
//
// The reference runs at 64^2 to 256^2 only; its cost grows as N^2, so the 512^2 timing is
// extrapolated as 16 x its 256^2 time (marked "extrapolated"); --reference-512 runs it.
// --threads-table times a threshold mask, a distance map and a dots image side by side at
// several thread counts (wall clock and CPU time).
// --write DIR writes each 2D mask of seed 1 as a 16-bit PGM (flat levels, pdsanalyze --mask
// reads it through OpenImageIO). --frontier prints the quality of 256^2 masks over the kernel
// width of the schedule's half-density stage (the knob that trades LF_half at 0.5 against the
// checkerboard fraction) and over the final swap pass's settings. --3d prints 64^3 masks' 3D
// figures and their z slices' 2D ones. --no-swaps makes every mask without the swap pass.
//
//   cmake --build build-masks --target pdsgen_bench_masks
//   build-masks/tools/pdsgen_bench_masks [--quick] [--timing-only | --quality-only] [--seeds N]
//                                        [--reference-512] [--write DIR] [--frontier] [--3d]
//                                        [--no-swaps]
//   build-masks/tools/pdsgen_bench_masks --threads-table [--side 4096] [--threads 1,2]
//                                        [--repeat 3] [--jobs threshold,distance,dots]
#include <time.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "metrics_mask.h"
#include "pdsgen/mask.h"
#include "pdsgen/mask_kernel.h"
#include "void_and_cluster_reference.h"

namespace {

double cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

double timed(const std::function<void()>& job) {
  const double start = cpu_seconds();
  job();
  return cpu_seconds() - start;
}

void write_pgm(const std::string& path, int width, int height,
               const std::vector<std::uint32_t>& rank) {
  std::ofstream out(path, std::ios::binary);
  out << "P5\n" << width << " " << height << "\n65535\n";
  for (std::uint32_t r : rank) {
    const std::uint32_t level = pdsgen::rank_level(r, rank.size(), 65536);
    out.put(static_cast<char>(level >> 8)).put(static_cast<char>(level & 0xff));
  }
}

using Ranks = std::vector<std::uint32_t>;

// --no-swaps: the masks without the final swap pass (MaskKernel::swap_passes 0), as before it.
bool swaps_default = true;

// Masks made once and shared by the timing and quality tables: (method, side, seed) -> ranks.
struct Masks {
  std::map<std::string, Ranks> made;
  std::map<std::string, double> seconds;

  // The default schedule, or with its half-density stage's sigma replaced (`middle_sigma` > 0).
  double middle_sigma = 0;
  bool swaps = swaps_default;                              // false: without the final swap pass
  std::function<void(pdsgen::detail::MaskKernel&)> tweak;  // changes the schedule, if set

  const Ranks& get(const std::string& method, int dimension, int side, std::uint64_t seed) {
    const std::string key = method + " " + std::to_string(dimension) + " " + std::to_string(side) +
                            " " + std::to_string(seed);
    auto found = made.find(key);
    if (found != made.end()) return found->second;
    Ranks rank;
    const double s = timed([&] {
      if (method == "pdsgen") {
        pdsgen::ThresholdParams params;
        params.dimension = dimension;
        params.size = {side, side, dimension == 3 ? side : 1};
        params.seed = seed;
        rank = pdsgen::detail::threshold_mask(params, kernel(dimension)).rank;
      } else {
        rank = pdsgen::bench::void_and_cluster_reference(side, side, 1.5, seed);
      }
    });
    seconds[key] = s;
    return made[key] = std::move(rank);
  }
  // The default schedule; with middle_sigma, the stages around half density get that width
  // (the neighbouring stages at least as wide), cutoffs at 3 sigma or more.
  pdsgen::detail::MaskKernel kernel(int dimension) const {
    pdsgen::detail::MaskKernel k = pdsgen::detail::default_mask_kernel(dimension);
    if (!swaps) k.swap_passes = 0;
    if (tweak) tweak(k);
    if (middle_sigma <= 0) return k;
    for (pdsgen::detail::MaskStage& stage : k.stages) {
      if (stage.until > 0.2 && stage.until < 0.9) {
        const bool middle = stage.until > 0.5 && stage.until < 0.8;
        stage.sigma = middle ? middle_sigma : std::max(stage.sigma, middle_sigma);
        stage.cutoff = std::max(stage.cutoff, 3 * stage.sigma);
      }
    }
    return k;
  }

  // The CPU seconds of making the mask; `keep` false forgets the mask (the large ones are not
  // measured for quality).
  double time_of(const std::string& method, int dimension, int side, std::uint64_t seed,
                 bool keep = true) {
    const std::string key = method + " " + std::to_string(dimension) + " " + std::to_string(side) +
                            " " + std::to_string(seed);
    get(method, dimension, side, seed);
    if (!keep) made.erase(key);
    return seconds[key];
  }
};

const double kLevels[] = {0.1, 0.25, 0.5, 0.75, 0.9};

// The figures of one row: means over seeds, except where a worst case or a range is named.
struct Quality {
  double lf_half[5] = {0, 0, 0, 0, 0};
  double lf_mean = 0;
  double touching_01 = 0, touching_09 = 0;  // the worst seed
  double grey = 0;
  double ring_low = 1e300, ring_high = 0;  // over levels, of the seeds' means
  double checkerboard = 0;
  bool flat = true, permutation = true;  // every seed
  double seam_low = 1e300, seam_high = 0;
};

// The metrics of each seed's mask (side^dimension pixels), or with `slices` of each of its z
// slices in turn (3D masks: the 2D figures a slice gives).
Quality measure(const std::vector<const Ranks*>& seeds, int side, std::uint64_t levels,
                int dimension = 2, bool slices = false) {
  Quality q;
  double ring[5] = {0, 0, 0, 0, 0};
  std::vector<pdsgen::analyze::Mask> masks;
  for (const Ranks* rank : seeds) {
    const auto s = static_cast<std::size_t>(side);
    const std::size_t depth = dimension == 3 ? s : 1, parts = slices ? depth : 1;
    for (std::size_t part = 0; part < parts; ++part) {
      pdsgen::analyze::Mask mask;
      mask.size = {s, s, slices ? 1 : depth};
      mask.levels = levels;
      const std::size_t first = part * s * s, count = mask.size[0] * mask.size[1] * mask.size[2];
      for (std::size_t i = first; i < first + count; ++i) {
        mask.values.push_back(
            pdsgen::rank_level((*rank)[i], rank->size(), static_cast<std::uint32_t>(levels)));
      }
      masks.push_back(std::move(mask));
    }
  }
  const double count = static_cast<double>(masks.size());
  for (const pdsgen::analyze::Mask& mask : masks) {
    const pdsgen::analyze::MaskMetrics m = pdsgen::analyze::analyze_mask(mask);
    for (int i = 0; i < 5; ++i) {
      const pdsgen::analyze::MaskLevel& l = m.levels[i];
      q.lf_half[i] += l.lf_half / count;
      q.lf_mean += l.lf_half / (5 * count);
      ring[i] += l.ring_peak / count;
      q.seam_low = std::min(q.seam_low, l.seam);
      q.seam_high = std::max(q.seam_high, l.seam);
    }
    q.touching_01 = std::max(q.touching_01, m.levels[0].touching);
    q.touching_09 = std::max(q.touching_09, m.levels[4].touching);
    q.grey += m.grey_low_band / count;
    q.checkerboard += m.checkerboard / count;
    q.flat = q.flat && m.flat == 0;
    q.permutation = q.permutation && m.permutation;
  }
  for (double r : ring) {
    q.ring_low = std::min(q.ring_low, r);
    q.ring_high = std::max(q.ring_high, r);
  }
  return q;
}

void print_quality_header(int seeds) {
  std::printf(
      "\nQuality (pdsanalyze --mask metrics; means over seeds 1-%d, touching the worst seed, ring "
      "peak the range over the five levels):\n\n"
      "| mask | bits | LF_half 0.1 | 0.25 | 0.5 | 0.75 | 0.9 | mean | touching 0.1 / 0.9 | grey "
      "band | ring peak | checkerboard 0.5 | levels | seam |\n"
      "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|---|\n",
      seeds);
}

// Integer levels are flat when each holds N / levels pixels, +-1; with fewer pixels than levels
// (16 bit below 256^2) each pixel has a level of its own instead.
const char* levels_text(const Quality& q) {
  if (q.permutation) return q.flat ? "flat, all distinct" : "all distinct";
  return q.flat ? "flat" : "not flat";
}

void print_quality_row(const std::string& name, int bits, const Quality& q) {
  std::printf(
      "| %s | %d | %.3f | %.3f | %.3f | %.3f | %.3f | %.4f | %.2f %% / %.2f %% | %.5f | "
      "%.2f-%.2f | %.3f | %s | %.2f-%.2f |\n",
      name.c_str(), bits, q.lf_half[0], q.lf_half[1], q.lf_half[2], q.lf_half[3], q.lf_half[4],
      q.lf_mean, 100 * q.touching_01, 100 * q.touching_09, q.grey, q.ring_low, q.ring_high,
      q.checkerboard, levels_text(q), q.seam_low, q.seam_high);
  std::fflush(stdout);
}

const char* const kJobNames[] = {"threshold", "distance", "dots"};

double wall_seconds() {
  timespec t{};
  clock_gettime(CLOCK_MONOTONIC, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

// --threads-table: wall-clock and CPU seconds (all threads) of a side^2 threshold mask, a
// side^2 distance map and a side^2 dots image (of a radius-4 saturated set, sampled once
// beforehand) at each thread count, the counts interleaved within each repetition so that a change
// in the machine's load touches them alike. Checks that every count gives the same ranks and
// distances.
int threads_table(int side, const std::vector<int>& counts, int repeats, const std::string& jobs) {
  pdsgen::SamplerParams sampling;
  sampling.extent = {static_cast<double>(side), static_cast<double>(side), 1};
  sampling.radius = 4;
  const pdsgen::PointSet points = pdsgen::sample(sampling);
  std::printf("side %d, %zu points for the distance map, %d repetitions, %d hardware threads\n",
              side, points.size(), repeats, pdsgen::hardware_threads());
  std::printf("| job | threads | wall s (each repetition) | CPU s (each) |\n|---|---|---|---|\n");
  struct Row {
    std::string wall, cpu;
  };
  std::map<std::pair<int, int>, Row> rows;  // (job, threads)
  std::vector<std::uint32_t> first_rank;
  std::vector<float> first_distance, first_dots;
  bool same = true;
  for (int r = 0; r < repeats; ++r) {
    for (int job = 0; job < 3; ++job) {
      if (jobs.find(kJobNames[job]) == std::string::npos) continue;
      for (int threads : counts) {
        const double wall = wall_seconds(), cpu = cpu_seconds();
        if (job == 0) {
          pdsgen::ThresholdParams params;
          params.size = {side, side, 1};
          params.threads = threads;
          std::vector<std::uint32_t> rank = pdsgen::threshold_mask(params).rank;
          if (first_rank.empty()) {
            first_rank = std::move(rank);
          } else if (rank != first_rank) {
            same = false;
          }
        } else {
          std::vector<float> image = job == 1 ? pdsgen::rasterize_distance(points, {}, threads)
                                              : pdsgen::rasterize_dots(points, {}, threads);
          std::vector<float>& first = job == 1 ? first_distance : first_dots;
          if (first.empty()) {
            first = std::move(image);
          } else if (image != first) {
            same = false;
          }
        }
        Row& row = rows[{job, threads}];
        char text[64];
        std::snprintf(text, sizeof text, "%s%.2f", row.wall.empty() ? "" : " ",
                      wall_seconds() - wall);
        row.wall += text;
        std::snprintf(text, sizeof text, "%s%.2f", row.cpu.empty() ? "" : " ", cpu_seconds() - cpu);
        row.cpu += text;
      }
    }
  }
  for (const auto& [key, row] : rows) {
    std::printf("| %s %d^2 | %d | %s | %s |\n", kJobNames[key.first], side, key.second,
                row.wall.c_str(), row.cpu.c_str());
  }
  std::printf("same result for every thread count: %s\n", same ? "yes" : "NO");
  return same ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc > 1 && !std::strcmp(argv[1], "--threads-table")) {
    int side = 4096, repeats = 3;
    std::vector<int> counts{1, 2};
    std::string jobs = "threshold,distance,dots";
    for (int i = 2; i + 1 < argc; i += 2) {
      if (!std::strcmp(argv[i], "--side")) {
        side = std::atoi(argv[i + 1]);
      } else if (!std::strcmp(argv[i], "--repeat")) {
        repeats = std::atoi(argv[i + 1]);
      } else if (!std::strcmp(argv[i], "--jobs")) {
        jobs = argv[i + 1];
      } else if (!std::strcmp(argv[i], "--threads")) {
        counts.clear();
        for (const char* p = argv[i + 1]; *p;) {
          counts.push_back(std::atoi(p));
          while (*p && *p != ',') ++p;
          if (*p) ++p;
        }
      }
    }
    return threads_table(side, counts, repeats, jobs);
  }
  bool quick = false, reference_512 = false, timing = true, quality = true, frontier = false,
       three_d = false;
  int seed_count = 4;
  std::string write_dir;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--quick")) {
      quick = true;
    } else if (!std::strcmp(argv[i], "--reference-512")) {
      reference_512 = true;
    } else if (!std::strcmp(argv[i], "--timing-only")) {
      quality = false;
    } else if (!std::strcmp(argv[i], "--quality-only")) {
      timing = false;
    } else if (!std::strcmp(argv[i], "--3d")) {
      three_d = true;
      timing = quality = false;
    } else if (!std::strcmp(argv[i], "--frontier")) {
      frontier = true;
      timing = quality = false;
    } else if (!std::strcmp(argv[i], "--no-swaps")) {
      swaps_default = false;
    } else if (!std::strcmp(argv[i], "--seeds") && i + 1 < argc) {
      seed_count = std::atoi(argv[++i]);
    } else if (!std::strcmp(argv[i], "--write") && i + 1 < argc) {
      write_dir = argv[++i];
    } else {
      seed_count = 0;
    }
  }
  if (seed_count < 1 || (!timing && !quality && !frontier && !three_d)) {
    std::fprintf(stderr,
                 "usage: %s [--quick] [--timing-only | --quality-only] [--seeds N>=1] "
                 "[--reference-512] [--write DIR] [--frontier] [--3d] [--no-swaps]\n",
                 argv[0]);
    return 2;
  }
  Masks masks;
  if (timing) {
    struct Case {
      int dimension, side;
    };
    std::vector<Case> cases{{2, 128}, {2, 256}, {2, 512}};
    if (!quick) cases.insert(cases.end(), {{2, 4096}, {3, 64}, {3, 128}});
    std::printf("| mask | pdsgen CPU s | reference void-and-cluster CPU s |\n|---|---|---|\n");
    for (const Case& c : cases) {
      const bool keep = c.dimension == 2 && c.side <= 512;
      const double ours = masks.time_of("pdsgen", c.dimension, c.side, 1, keep);
      std::string reference = "-";
      if (c.dimension == 2 && (c.side <= 256 || (c.side == 512 && reference_512))) {
        reference = std::to_string(masks.time_of("reference", 2, c.side, 1)).substr(0, 6);
      } else if (c.dimension == 2 && c.side == 512) {
        reference = "~" + std::to_string(16 * masks.time_of("reference", 2, 256, 1)).substr(0, 5) +
                    " (extrapolated)";
      }
      const std::string name = std::to_string(c.side) + (c.dimension == 3 ? "^3" : "^2");
      std::printf("| %s | %.3f | %s |\n", name.c_str(), ours, reference.c_str());
      std::fflush(stdout);
    }
  }
  if (quality) {
    print_quality_header(seed_count);
    for (int side : {64, 128, 256, 512}) {
      for (const std::string method : {"pdsgen", "reference"}) {
        if (method == "reference" && side == 512 && !reference_512) continue;
        std::vector<const Ranks*> seeds;
        for (int seed = 1; seed <= seed_count; ++seed) {
          seeds.push_back(&masks.get(method, 2, side, static_cast<std::uint64_t>(seed)));
        }
        const std::string name =
            (method == "pdsgen" ? "pdsgen " : "reference sigma 1.5 ") + std::to_string(side) + "^2";
        for (int bits : {8, 16}) {
          print_quality_row(name, bits, measure(seeds, side, std::uint64_t{1} << bits));
        }
      }
    }
  }
  if (three_d) {
    std::printf("64^3 masks, 8 bit: 3D metrics (26-neighbour touching) and z slices (2D):\n");
    print_quality_header(seed_count);
    std::vector<const Ranks*> seeds;
    double seconds = 0;
    for (int seed = 1; seed <= seed_count; ++seed) {
      seconds += masks.time_of("pdsgen", 3, 64, static_cast<std::uint64_t>(seed));
      seeds.push_back(&masks.get("pdsgen", 3, 64, static_cast<std::uint64_t>(seed)));
    }
    char name[64];
    std::snprintf(name, sizeof name, "pdsgen 64^3, 3D (%.2f CPU s)", seconds / seed_count);
    print_quality_row(name, 8, measure(seeds, 64, 256, 3));
    print_quality_row("pdsgen 64^3, z slices", 8, measure(seeds, 64, 256, 3, true));
  }
  if (frontier) {
    std::printf("Frontier over the half-density stage's sigma (256^2, 8 bit):\n");
    print_quality_header(seed_count);
    for (double sigma : {1.05, 1.15, 1.25, 1.35, 1.5}) {
      Masks tuned;
      tuned.middle_sigma = sigma;
      std::vector<const Ranks*> seeds;
      double seconds = 0;
      for (int seed = 1; seed <= seed_count; ++seed) {
        seconds += tuned.time_of("pdsgen", 2, 256, static_cast<std::uint64_t>(seed));
        seeds.push_back(&tuned.get("pdsgen", 2, 256, static_cast<std::uint64_t>(seed)));
      }
      char name[64];
      std::snprintf(name, sizeof name, "sigma %.2f (%.3f CPU s)", sigma, seconds / seed_count);
      print_quality_row(name, 8, measure(seeds, 256, 256));
    }
  }
  if (frontier) {
    std::printf("\nFrontier over the swap pass (256^2, 8 bit; the others as the default):\n");
    print_quality_header(seed_count);
    struct Variant {
      const char* name;
      int passes, reach;
      double gap, levels;
    };
    for (const Variant& v :
         {Variant{"no swaps", 0, 3, 0.05, 0.3}, Variant{"reach 2", 1, 2, 0.05, 0.3},
          Variant{"reach 3 (default)", 1, 3, 0.05, 0.3},
          Variant{"reach 3, gap 0.03", 1, 3, 0.03, 0.3},
          Variant{"reach 3, gap 0.1", 1, 3, 0.1, 0.3},
          Variant{"reach 3, levels 0.2", 1, 3, 0.05, 0.2},
          Variant{"reach 3, levels 1", 1, 3, 0.05, 1.0},
          Variant{"reach 2, gap 0.1, no levels' term", 1, 2, 0.1, 0.0},
          Variant{"reach 3, two passes", 2, 3, 0.05, 0.3}}) {
      Masks tuned;
      tuned.tweak = [&](pdsgen::detail::MaskKernel& k) {
        k.swap_passes = v.passes;
        k.swap_reach = v.reach;
        k.swap_gap = v.gap;
        k.swap_levels = v.levels;
      };
      std::vector<const Ranks*> seeds;
      double seconds = 0;
      for (int seed = 1; seed <= seed_count; ++seed) {
        seconds += tuned.time_of("pdsgen", 2, 256, static_cast<std::uint64_t>(seed));
        seeds.push_back(&tuned.get("pdsgen", 2, 256, static_cast<std::uint64_t>(seed)));
      }
      char name[96];
      std::snprintf(name, sizeof name, "%s (%.3f CPU s)", v.name, seconds / seed_count);
      print_quality_row(name, 8, measure(seeds, 256, 256));
    }
  }
  if (!write_dir.empty()) {
    for (const auto& [key, rank] : masks.made) {
      char method[16];
      int dimension = 0, side = 0;
      unsigned long long seed = 0;
      if (std::sscanf(key.c_str(), "%15s %d %d %llu", method, &dimension, &side, &seed) != 4 ||
          dimension != 2 || seed != 1 || side > 512) {
        continue;
      }
      write_pgm(write_dir + "/" + method + "_" + std::to_string(side) + ".pgm", side, side, rank);
    }
  }
  return 0;
}
