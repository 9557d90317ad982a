// The Python module's docstrings (help(pdsgen.sample) and so on): what man pdsgen says, in
// Python terms.
#pragma once

namespace pdsgen::python {

inline constexpr const char* kModuleDoc =
    R"(Tileable blue noise: exact, maximal Poisson-disk point sets and masks.

sample()     points of random sequential adsorption (RSA) in a periodic or bounded box
mask()       dot, distance, cellular or full-rank threshold (dither) masks as arrays
rasterize()  dot, distance or cellular masks of your own points

Lengths are in box units: one unit is one pixel of a mask. Every call is deterministic: the
same arguments give bit-identical arrays on every run and machine, and the same numbers as
the pdsgen command line (pdsgen.sample(tile=(512, 512), radius=4, seed=1) equals the points
of `pdsgen --tile 512 --radius 4 --seed 1 -o points.npy`).

Long calls release the GIL. Ctrl-C stops sample(), mask() and rasterize() with
KeyboardInterrupt at the library's next progress report (about every millisecond: sampling,
building a threshold mask and rasterizing all report). Bad arguments raise TypeError or ValueError naming the argument; a call
whose estimated memory exceeds max_memory raises MemoryError before allocating anything.
)";

inline constexpr const char* kSampleDoc =
    R"(sample(tile=512, radius=4.0, *, dim=None, seed=1, boundary='periodic', time=None, count=None, normalize=False, return_times=False, max_memory=2**33, progress=None, threads=None, density=None, radius_map=None, radius_max=None, conflict='max', return_radii=False)

Sample a Poisson-disk point set: random sequential adsorption (naive dart throwing of a
Poisson process, a dart kept when it is at least `radius` from every kept point), run to
saturation unless `time` or `count` stops it earlier. Jones & Karger's linear-time algorithm,
exact: no approximation of the law.

Returns an (N, d) float64 C-contiguous array of coordinates in [0, extent) per axis (or
[0, 1) with normalize=True), in the sampler's order (a sweep of the grid, roughly row by
row); with return_times=True a tuple (points, times), times an (N,) float64 array of the
dimensionless arrival times (sort by it for arrival order); with return_radii=True (a map
only) the (N,) float64 radius of each point comes last: (points, radii) or
(points, times, radii). The arrays own the sampler's buffers: nothing is copied.

Guarantees:
- every pair of points is at least `radius` apart (torus metric when periodic);
- at saturation the set is maximal: every point of the box is within `radius` of a point;
- the law is exactly RSA's; a run stopped at time tau is exactly the saturated run's points
  with time <= tau, and count=N its N earliest points;
- the same arguments give the same bits on every run and machine (and as the CLI);
- O(N) time and memory (about 50 bytes per point in 2D, 430 to 500 in 3D).

Arguments (the pdsgen command line's options and defaults):
tile         N (a square, or a cube with dim=3), (W, H) or (W, H, D): positive box
             extents; a periodic box needs every extent > 2 * radius.
radius       minimum distance R between points, > 0.
dim          2 or 3 when tile is one number (default 2); implied by a tuple.
seed         an integer from 0 to 2**64 - 1.
boundary     'periodic' (the box wraps, the points tile) or 'bounded'.
time         stop at dimensionless time tau >= 0 (darts per unit volume times the volume of a
             ball of radius R/2; the coverage is close to tau while it is small).
count        stop after the first `count` points in arrival order (>= 1; ValueError when
             saturation holds fewer). Excludes time.
normalize    divide the coordinates by the tile extents.
return_times also return the arrival times.
max_memory   refuse (MemoryError) a call whose estimated peak exceeds this many bytes
             (default 8 GiB, as --max-memory 8G).
progress     None, or a callable called with the fraction done (0 to 1) about every 0.1 s
             and at the end; an exception it raises stops the call and propagates.
threads      None (the machine's hardware threads) or 1 to 1024. Sampling itself runs on
             one thread for now; masks and rasterizing share the work. The result is the
             same for every count.

Variable density (as the CLI's --density, --radius-map, --radius-max and --conflict; man
pdsgen, VARIABLE DENSITY):
density      None, or a float32/float64 array of relative point densities >= 0: shape
             (H, W) for a 2D tile, (D, H, W) for a 3D one (row 0 at y = 0, as mask()
             returns images), any resolution, stretched over the tile and interpolated
             linearly (periodically when the boundary is). The radius at x is
             radius / v(x)**(1/d), capped at radius_max; v = 1 gives `radius`, and no point
             lies where v = 0. Converted to C-ordered float32; integer arrays are refused
             (divide an 8-bit image by 255.0).
radius_map   None, or an array as for density holding radii (> 0, box units) instead.
radius_max   the largest radius anywhere (default: radius / (smallest positive
             density)**(1/d), or the radius map's largest value); >= radius for a density.
conflict     'max': two points conflict when closer than the larger of their radii (no
             point within its own radius of another); 'sum': closer than the mean of the
             two (hard balls of diameter r).
return_radii also return each point's radius (with a map).
`radius` remains the unit of time (tau = t * volume of a ball of radius radius/2).

Raises TypeError or ValueError naming the argument, MemoryError over max_memory, and
KeyboardInterrupt on Ctrl-C.
)";

inline constexpr const char* kMaskDoc =
    R"(mask(kind='dots', tile=512, radius=None, *, dim=None, seed=1, channels=1, dtype='float32', boundary='periodic', time=None, count=None, max_memory=2**33, progress=None, threads=None, density=None, radius_map=None, radius_max=None, conflict='max')

Make a mask image as a NumPy array, as `pdsgen --mask KIND` writes it, with one pixel per
unit of the tile. Shape (H, W) in 2D and (D, H, W) in 3D, with a last axis of `channels`
when there are several; C-contiguous, owning the library's buffer.

kind:
'dots'       1 (the type's maximum) at the pixel of each point of sample(...), 0 elsewhere.
'distance'   each pixel centre's distance to the nearest point, in pixels (torus distance
             when periodic: tileable Worley F1); in uint8/uint16, d / radius clamped to 1.
'cells'      each pixel takes its nearest point's stable random value in [0, 1).
'threshold'  a full-rank blue-noise dither mask: every pixel has a distinct rank, the pixels
             below any fraction f form a blue-noise pattern of exactly floor(f * N) pixels;
             floats hold (rank + 0.5) / N, uint8/uint16 exactly flat levels (each holds
             N / levels pixels, +-1). Its lowest ranks are exactly a maximal Poisson-disk set
             of radius `radius` (default 3) on the pixel lattice. Always periodic.

Arguments:
tile         N, (W, H) or (W, H, D): whole numbers from 1 to 65536.
radius       the points' minimum distance (default 4), or the threshold mask's Poisson-disk
             radius (> 1; default 3).
channels     1 to 4 independent patterns (channel 0 uses `seed`, the others seeds derived
             from it, as the CLI's --channels).
dtype        'uint8', 'uint16', 'float16', 'float32' (default) or 'float64'; integer types
             hold round(value * max), as the CLI's images do.
dim, seed, boundary, time, count, max_memory, progress, threads, density, radius_map,
radius_max, conflict: as for sample() (time, count, 'bounded' and the maps do not apply to
             threshold masks). mask('dots', tile=(512, 512), density=d) stipples d.

Deterministic: the same arguments give the same array, equal to the pixels of the CLI's image
of the same pattern. Raises TypeError or ValueError naming the argument, MemoryError over
max_memory, and KeyboardInterrupt on Ctrl-C.
)";

inline constexpr const char* kRasterizeDoc =
    R"(rasterize(points, tile, kind='dots', *, radius=4.0, seed=1, channels=1, dtype='float32', boundary='periodic', max_memory=2**33, threads=None)

Rasterize your own points into a 'dots', 'distance' or 'cells' mask (see mask()), as
`pdsgen --input FILE --mask KIND` does: one pixel per unit of the tile.

points       an (N, d) array of numbers (converted to float64), each coordinate in
             [0, extent) of its axis; d is the number of tile extents.
tile         N, (W, H) or (W, H, D): whole numbers from 1 to 65536.
radius       for 'distance' in uint8/uint16: pixels hold d / radius clamped to 1.
seed         the cells' random values (channel c > 0 uses a seed derived from it).
channels     1 to 4; more than one only for 'cells' (other kinds would repeat one pattern).
boundary     'periodic' (torus distances, a tileable image) or 'bounded'.
dtype, max_memory, threads: as for mask().

Returns (H, W[, channels]) or (D, H, W[, channels]). Raises TypeError or ValueError naming
the argument (a point outside the tile is 'points[i]: ...'), MemoryError over max_memory,
and KeyboardInterrupt on Ctrl-C.
)";

}  // namespace pdsgen::python
