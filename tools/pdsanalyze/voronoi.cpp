// The exact largest empty ball of a periodic point set, from each point's Voronoi cell.
//
// Why this is exact: the distance to the nearest point, D(x), equals |x - p| on the Voronoi
// cell of p. A cell is convex and |x - p| is convex, so D's maximum over a cell lies at one of
// its vertices, and the largest empty ball is the largest vertex distance over all cells. Each
// cell is built by clipping the box [-L/2, L/2]^d around p (the bisectors with p's own images)
// by the bisector half-space {x : x.u <= |u|^2 / 2} of every other point image u, visited in
// order of increasing |u|. Once |u| > 2 r_max, where r_max is the current cell's largest vertex
// distance, the cell lies inside the ball |x| <= r_max and hence inside that and every later
// half-space: no further point can cut it, so the cell is complete. The neighbour search sees
// every image, so small tiles and degenerate inputs (lattices, cocircular points) need no
// special case. The only error is floating-point rounding of the vertices, about 1e-15 of the
// tile size.
//
// Bounded work whatever the layout: the points come from a k-d tree (point_tree.h), best
// first, and a subtree is skipped when its box misses every ball B(v, |v|) around a vertex v of
// the current cell: a point u cuts the cell exactly when it lies in such a ball
// (v.u > |u|^2 / 2). So the cell of a point at the edge of a dense cluster, which reaches far
// out and whose 2 r_max ball holds the whole cluster, still only opens the few subtrees along
// its own faces. A subtree's points are bounded twice: by the tree's axis-aligned box, and by a
// box along their principal axes (Frame), which for points on a line of any direction is a thin
// segment where the axis-aligned box of a diagonal segment is a square. Without it, the cells
// of points on a diagonal line, strips as long as the tile whose vertex balls are tangent to
// the line, open every subtree whose square bulges into those balls: about sqrt(n) leaves per
// cell. Coincident copies share one site (their bisector is undefined and their cells are the
// same): the cell is built once and counted once per copy. Skipping only points that cannot
// cut, in the same order (the search's entries are totally ordered, ties included), the cells
// are the same as from a search of every point.
#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>

#include "metrics_points.h"
#include "point_tree.h"

namespace pdsgen::analyze {
namespace {

using Vec = std::array<double, 3>;

double dot(const Vec& a, const Vec& b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
Vec sub(const Vec& a, const Vec& b) {
  return {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
}
Vec cross(const Vec& a, const Vec& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
Vec lerp(const Vec& a, const Vec& b, double t) {
  return {a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]), a[2] + t * (b[2] - a[2])};
}

// A convex cell around the origin: in 2D one polygon (counter-clockwise), in 3D a list of
// faces, each a polygon ordered counter-clockwise seen from outside.
struct Cell {
  int d = 2;
  std::vector<std::vector<Vec>> faces;
  std::vector<std::vector<Vec>> scratch;

  void box(const Vec& half) {
    const double x = half[0], y = half[1], z = half[2];
    if (d == 2) {
      faces = {{{-x, -y, 0}, {x, -y, 0}, {x, y, 0}, {-x, y, 0}}};
      return;
    }
    faces = {
        {{-x, -y, -z}, {-x, y, -z}, {x, y, -z}, {x, -y, -z}},  // z = -z, normal -z
        {{-x, -y, z}, {x, -y, z}, {x, y, z}, {-x, y, z}},      // z = +z
        {{-x, -y, -z}, {x, -y, -z}, {x, -y, z}, {-x, -y, z}},  // y = -y
        {{-x, y, -z}, {-x, y, z}, {x, y, z}, {x, y, -z}},      // y = +y
        {{-x, -y, -z}, {-x, -y, z}, {-x, y, z}, {-x, y, -z}},  // x = -x
        {{x, -y, -z}, {x, y, -z}, {x, y, z}, {x, -y, z}},      // x = +x
    };
  }

  // Whether some vertex v may have a point of the box [lo, hi] in its ball B(v, |v|), with a
  // margin far above rounding (a false "yes" only costs a visit).
  bool box_may_cut(const Vec& lo, const Vec& hi) const {
    for (const auto& face : faces)
      for (const Vec& v : face) {
        double g2 = 0;
        for (int a = 0; a < d; ++a) {
          const double g = v[a] < lo[a] ? lo[a] - v[a] : (v[a] > hi[a] ? v[a] - hi[a] : 0.0);
          g2 += g * g;
        }
        if (g2 * (1 - 1e-9) <= dot(v, v) * (1 + 1e-9)) return true;
      }
    return false;
  }

  // The same for a box in another frame: [lo, hi] along the orthonormal `axes`, from `origin`
  // (the frame's centre, relative to the site). Twice box_may_cut's margin: a box this test refuses
  // holds no point that box_may_cut would accept.
  bool frame_may_cut(const std::array<Vec, 3>& axes, const Vec& origin, const Vec& lo,
                     const Vec& hi) const {
    Vec base{0, 0, 0};
    for (int a = 0; a < d; ++a) base[a] = dot(axes[a], origin);
    for (const auto& face : faces)
      for (const Vec& v : face) {
        double g2 = 0;
        for (int a = 0; a < d; ++a) {
          const double t = dot(axes[a], v) - base[a];
          const double g = t < lo[a] ? lo[a] - t : (t > hi[a] ? t - hi[a] : 0.0);
          g2 += g * g;
        }
        if (g2 * (1 - 2e-9) <= dot(v, v) * (1 + 2e-9)) return true;
      }
    return false;
  }

  double max_radius2(Vec* where) const {
    double best = 0;
    for (const auto& face : faces)
      for (const Vec& v : face) {
        const double r2 = dot(v, v);
        if (r2 > best) {
          best = r2;
          if (where) *where = v;
        }
      }
    return best;
  }

  // Keeps {x : x.u <= h}. Returns whether anything was cut away.
  bool clip(const Vec& u, double h) {
    if (d == 2) return clip_polygon(u, h);
    bool any_outside = false;
    for (const auto& face : faces)
      for (const Vec& v : face)
        if (dot(v, u) > h) any_outside = true;
    if (!any_outside) return false;
    scratch.clear();
    std::vector<Vec> cut;
    for (const auto& face : faces) {
      std::vector<Vec> kept;
      const std::size_t n = face.size();
      for (std::size_t i = 0; i < n; ++i) {
        const Vec& a = face[i];
        const Vec& b = face[(i + 1) % n];
        const double sa = dot(a, u) - h, sb = dot(b, u) - h;
        if (sa <= 0) kept.push_back(a);
        if ((sa <= 0) != (sb <= 0)) {
          const Vec x = lerp(a, b, sa / (sa - sb));
          kept.push_back(x);
          cut.push_back(x);
        }
      }
      if (kept.size() >= 3) scratch.push_back(std::move(kept));
    }
    if (d == 3 && cut.size() >= 3) scratch.push_back(cap(cut, u));
    faces.swap(scratch);
    return true;
  }

  // 2D: Sutherland-Hodgman on the one polygon, into a reused buffer (this runs ~30 times per
  // point, so no allocation).
  std::vector<Vec> buffer;
  bool clip_polygon(const Vec& u, double h) {
    std::vector<Vec>& poly = faces.front();
    bool any_outside = false;
    for (const Vec& v : poly)
      if (v[0] * u[0] + v[1] * u[1] > h) any_outside = true;
    if (!any_outside) return false;
    buffer.clear();
    const std::size_t n = poly.size();
    for (std::size_t i = 0; i < n; ++i) {
      const Vec& a = poly[i];
      const Vec& b = poly[i + 1 == n ? 0 : i + 1];
      const double sa = a[0] * u[0] + a[1] * u[1] - h, sb = b[0] * u[0] + b[1] * u[1] - h;
      if (sa <= 0) buffer.push_back(a);
      if ((sa <= 0) != (sb <= 0)) buffer.push_back(lerp(a, b, sa / (sa - sb)));
    }
    poly.swap(buffer);
    return true;
  }

  // The new face on the cutting plane: the cut points ordered by angle around their centroid,
  // counter-clockwise seen from +u (outside), near-duplicates removed.
  static std::vector<Vec> cap(std::vector<Vec>& points, const Vec& u) {
    Vec c{0, 0, 0};
    for (const Vec& p : points)
      for (int a = 0; a < 3; ++a) c[a] += p[a] / static_cast<double>(points.size());
    const double un = std::sqrt(dot(u, u));
    const Vec n{u[0] / un, u[1] / un, u[2] / un};
    Vec e1 = std::abs(n[0]) < 0.9 ? cross(n, Vec{1, 0, 0}) : cross(n, Vec{0, 1, 0});
    const double e1n = std::sqrt(dot(e1, e1));
    for (double& x : e1) x /= e1n;
    const Vec e2 = cross(n, e1);
    std::vector<std::pair<double, Vec>> sorted;
    for (const Vec& p : points) {
      const Vec r = sub(p, c);
      sorted.emplace_back(std::atan2(dot(r, e2), dot(r, e1)), p);
    }
    std::sort(sorted.begin(), sorted.end(),
              [](const auto& a, const auto& b) { return a.first < b.first; });
    std::vector<Vec> face;
    const double tol2 = 1e-24 * dot(u, u);
    for (const auto& [angle, p] : sorted) {
      (void)angle;
      if (!face.empty()) {
        const Vec dv = sub(p, face.back());
        if (dot(dv, dv) <= tol2) continue;
      }
      face.push_back(p);
    }
    while (face.size() > 1) {
      const Vec dv = sub(face.front(), face.back());
      if (dot(dv, dv) > tol2) break;
      face.pop_back();
    }
    return face;
  }

  double volume() const {
    if (d == 2) {
      const auto& f = faces.front();
      double area = 0;
      for (std::size_t i = 0; i < f.size(); ++i) {
        const Vec& a = f[i];
        const Vec& b = f[(i + 1) % f.size()];
        area += a[0] * b[1] - a[1] * b[0];
      }
      return 0.5 * area;
    }
    double v = 0;
    for (const auto& f : faces)
      for (std::size_t i = 1; i + 1 < f.size(); ++i) v += dot(f[0], cross(f[i], f[i + 1]));
    return v / 6.0;
  }
};

// A tree node's points in their own frame: the box [lo, hi] along their principal axes, from
// their mean, widened by `slack` (far above the rounding of the projections, so that no point's
// distance to a vertex, as the searches compute it, is below the box's).
struct Frame {
  Vec centre{0, 0, 0};
  std::array<Vec, 3> axes{};
  Vec lo{0, 0, 0}, hi{0, 0, 0};

  // A lower bound for the squared distance from the site to the points, the frame's centre at
  // `origin` from the site: never above a point's squared displacement as the search computes
  // it, the slack being far above rounding.
  double distance2(int d, const Vec& origin) const {
    double s = 0;
    for (int a = 0; a < d; ++a) {
      const double t = -dot(axes[a], origin);
      const double g = t < lo[a] ? lo[a] - t : (t > hi[a] ? t - hi[a] : 0.0);
      s += g * g;
    }
    return s;
  }
};

// The eigenvectors of a symmetric matrix (cyclic Jacobi rotations; 3 x 3, or 2 x 2 in its
// upper-left corner), as orthonormal rows; `m` ends diagonal, the eigenvalues on it.
std::array<Vec, 3> principal_axes(int d, std::array<Vec, 3>& m) {
  std::array<Vec, 3> axes{Vec{1, 0, 0}, Vec{0, 1, 0}, Vec{0, 0, 1}};
  for (int sweep = 0; sweep < 16; ++sweep) {
    double off = 0, all = 0;
    for (int i = 0; i < d; ++i)
      for (int j = 0; j < d; ++j) (i == j ? all : off) += m[i][j] * m[i][j];
    if (off <= 1e-30 * (all + off)) break;
    for (int i = 0; i < d; ++i)
      for (int j = i + 1; j < d; ++j) {
        if (m[i][j] == 0) continue;
        const double theta = 0.5 * std::atan2(2 * m[i][j], m[j][j] - m[i][i]);
        const double c = std::cos(theta), sn = std::sin(theta);
        for (int k = 0; k < d; ++k) {  // m <- m R, then R^T m
          const double a = m[k][i], b = m[k][j];
          m[k][i] = c * a - sn * b;
          m[k][j] = sn * a + c * b;
        }
        for (int k = 0; k < d; ++k) {
          const double a = m[i][k], b = m[j][k];
          m[i][k] = c * a - sn * b;
          m[j][k] = sn * a + c * b;
        }
        for (int k = 0; k < d; ++k) {
          const double a = axes[i][k], b = axes[j][k];
          axes[i][k] = c * a - sn * b;
          axes[j][k] = sn * a + c * b;
        }
      }
  }
  return axes;
}

// Sorts v[0, d) (d at most 3) into increasing order.
void sort_first(int d, Vec& v) {
  for (int i = 1; i < d; ++i)
    for (int j = i; j > 0 && v[j] < v[j - 1]; --j) std::swap(v[j], v[j - 1]);
}

// The frames of the nodes where they are worth testing (frame_of[node], -1 elsewhere): where the
// standard deviation along some principal axis, in increasing order, is below a quarter of that
// along the coordinate axis of the same rank (a tilted line or plane; not a cloud, a lattice or
// a line along an axis, whose box is as tight).
struct Frames {
  std::vector<std::int32_t> frame_of;
  std::vector<Frame> frames;
};

Frames node_frames(const detail::PointTree& tree, double slack) {
  const int d = tree.dimension();
  Frames out;
  out.frame_of.assign(tree.nodes(), -1);
  for (std::size_t k = 0; k < tree.nodes(); ++k) {
    const detail::PointTree::Node& node = tree.node(static_cast<std::int32_t>(k));
    // Moments about the box's centre (the axes need not be exact: any orthonormal frame bounds
    // the points, these only make it tight).
    Vec mid{0, 0, 0}, mean{0, 0, 0};
    std::array<Vec, 3> spread{};
    for (int a = 0; a < d; ++a) mid[a] = 0.5 * (node.lo[a] + node.hi[a]);
    const double count = node.end - node.begin;
    for (std::uint32_t i = node.begin; i < node.end; ++i) {
      const double* q = tree.point(tree.items()[i]);
      for (int a = 0; a < d; ++a) {
        mean[a] += (q[a] - mid[a]) / count;
        for (int b = 0; b < d; ++b) spread[a][b] += (q[a] - mid[a]) * (q[b] - mid[b]) / count;
      }
    }
    for (int a = 0; a < d; ++a)
      for (int b = 0; b < d; ++b) spread[a][b] -= mean[a] * mean[b];
    Vec along_axes{0, 0, 0}, along_principal{0, 0, 0};
    for (int a = 0; a < d; ++a) along_axes[a] = spread[a][a];
    Frame f;
    f.axes = principal_axes(d, spread);
    for (int a = 0; a < d; ++a) along_principal[a] = spread[a][a];
    sort_first(d, along_axes);
    sort_first(d, along_principal);
    bool useful = false;
    for (int a = 0; a < d; ++a) useful = useful || along_principal[a] < 0.0625 * along_axes[a];
    if (!useful) continue;
    for (int a = 0; a < d; ++a) {
      f.centre[a] = mid[a] + mean[a];
      f.lo[a] = std::numeric_limits<double>::infinity();
      f.hi[a] = -f.lo[a];
    }
    for (std::uint32_t i = node.begin; i < node.end; ++i) {
      const double* q = tree.point(tree.items()[i]);
      const Vec r = sub(Vec{q[0], q[1], q[2]}, f.centre);
      for (int a = 0; a < d; ++a) {
        f.lo[a] = std::min(f.lo[a], dot(f.axes[a], r));
        f.hi[a] = std::max(f.hi[a], dot(f.axes[a], r));
      }
    }
    for (int a = 0; a < d; ++a) {
      f.lo[a] -= slack;
      f.hi[a] += slack;
    }
    out.frame_of[k] = static_cast<std::int32_t>(out.frames.size());
    out.frames.push_back(f);
  }
  return out;
}

}  // namespace

double largest_empty_ball(const Points& points, std::array<double, 3>* center,
                          std::vector<double>* nearest, double* volume) {
  const int d = points.dimension;
  const std::vector<double> pos = detail::wrap_positions(d, points.extent, points.positions);
  const std::size_t n = pos.size() / 3;
  auto at = [&](std::uint32_t i) { return pos.data() + std::size_t{i} * 3; };

  // Distinct sites (the lowest index of each position) and each point's site.
  std::vector<std::uint32_t> order(n);
  for (std::size_t i = 0; i < n; ++i) order[i] = static_cast<std::uint32_t>(i);
  std::sort(order.begin(), order.end(), [&](std::uint32_t x, std::uint32_t y) {
    const double *p = at(x), *q = at(y);
    if (p[0] != q[0]) return p[0] < q[0];
    if (p[1] != q[1]) return p[1] < q[1];
    if (p[2] != q[2]) return p[2] < q[2];
    return x < y;
  });
  std::vector<std::uint32_t> sites, copies, site_of(n);
  for (std::size_t k = 0; k < n; ++k) {
    const std::uint32_t i = order[k];
    if (k == 0 || !std::equal(at(i), at(i) + 3, at(order[k - 1]))) {
      sites.push_back(i);
      copies.push_back(0);
    }
    site_of[i] = static_cast<std::uint32_t>(sites.size() - 1);
    ++copies.back();
  }
  const detail::PointTree tree(d, pos, sites);
  // Rounding of the frames' projections and of the searches' displacements is a few units in
  // the last place of the largest coordinate (about the tile's, with its images).
  double largest = 0;
  for (int a = 0; a < d; ++a) largest = std::max(largest, points.extent[a]);
  const Frames frames = node_frames(tree, 1e-12 * largest);

  Vec half{0, 0, 0};
  for (int a = 0; a < d; ++a) half[a] = 0.5 * points.extent[a];
  // The box's corner bounds every cell's r_max; no point farther than 2 r_max can cut.
  const std::vector<Vec> shifts =
      detail::image_shifts(d, points.extent, 2 * std::sqrt(dot(half, half)));

  // Entries in one total order, ties broken by what they hold (points before nodes, then by
  // index and shift), so that the order in which points reach the cell does not depend on what
  // else the heap holds: skipping subtrees changes nothing else.
  int shift_bits = 0;
  while ((std::size_t{1} << shift_bits) < shifts.size()) ++shift_bits;
  const std::uint64_t shift_mask = (std::uint64_t{1} << shift_bits) - 1;
  constexpr std::uint64_t kNode = std::uint64_t{1} << 63;
  struct Entry {
    double r2;            // the point's squared distance, or a lower bound for a node's points
    Vec u;                // a point's displacement
    std::uint64_t which;  // point << shift_bits | shift, or kNode | node << shift_bits | shift
    bool operator>(const Entry& o) const { return r2 > o.r2 || (r2 == o.r2 && which > o.which); }
  };
  std::vector<Entry> heap;
  const auto push = [&](const Entry& e) {
    heap.push_back(e);
    std::push_heap(heap.begin(), heap.end(), std::greater<Entry>());
  };
  // A node's entry, at the larger of its two lower bounds.
  const auto push_node = [&](std::int32_t k, std::uint32_t shift, const double* p) {
    double r2 = tree.box_distance2(tree.node(k), shifts[shift], p);
    if (const std::int32_t f = frames.frame_of[k]; f >= 0) {
      const Frame& frame = frames.frames[f];
      Vec origin{0, 0, 0};
      for (int a = 0; a < d; ++a) origin[a] = (frame.centre[a] + shifts[shift][a]) - p[a];
      r2 = std::max(r2, frame.distance2(d, origin));
    }
    push({r2, {0, 0, 0}, kNode | static_cast<std::uint64_t>(k) << shift_bits | shift});
  };
  std::vector<double> site_r2(sites.size()), site_nn2(sites.size()), site_volume(sites.size());
  std::vector<Vec> site_where(sites.size());
  Cell cell;
  cell.d = d;
  for (std::size_t s = 0; s < sites.size(); ++s) {
    const std::uint32_t self = sites[s];
    const double* p = at(self);
    cell.box(half);
    double r_max2 = cell.max_radius2(nullptr);
    double nn2 = std::numeric_limits<double>::infinity();
    heap.clear();
    for (std::uint32_t k = 0; k < shifts.size(); ++k) push_node(tree.root(), k, p);
    while (!heap.empty()) {
      std::pop_heap(heap.begin(), heap.end(), std::greater<Entry>());
      const Entry e = heap.back();
      heap.pop_back();
      // Everything left is at least this far: too far to cut the cell.
      if (e.r2 > 4 * r_max2) break;
      const std::uint64_t index = (e.which & ~kNode) >> shift_bits;  // the point or node
      const auto shift_index = static_cast<std::uint32_t>(e.which & shift_mask);
      if (e.which < kNode) {
        if (e.r2 == 0 && index == self) continue;  // the point itself
        // Entries come in order of distance, so the first is the nearest neighbour.
        if (nn2 == std::numeric_limits<double>::infinity()) nn2 = e.r2;
        if (e.r2 > 0 && cell.clip(e.u, 0.5 * e.r2)) r_max2 = cell.max_radius2(nullptr);
        continue;
      }
      const auto node_index = static_cast<std::int32_t>(index);
      const detail::PointTree::Node& node = tree.node(node_index);
      const Vec& shift = shifts[shift_index];
      // Skip a box that no vertex ball reaches, once the nearest neighbour is known.
      if (nn2 < std::numeric_limits<double>::infinity()) {
        Vec lo{0, 0, 0}, hi{0, 0, 0};
        for (int a = 0; a < d; ++a) {
          lo[a] = (node.lo[a] + shift[a]) - p[a];
          hi[a] = (node.hi[a] + shift[a]) - p[a];
        }
        if (!cell.box_may_cut(lo, hi)) continue;
        if (const std::int32_t f = frames.frame_of[node_index]; f >= 0) {
          const Frame& frame = frames.frames[f];
          Vec origin{0, 0, 0};
          for (int a = 0; a < d; ++a) origin[a] = (frame.centre[a] + shift[a]) - p[a];
          if (!cell.frame_may_cut(frame.axes, origin, frame.lo, frame.hi)) continue;
        }
      }
      if (!node.leaf()) {
        for (const std::int32_t child : {node.left, node.right}) push_node(child, shift_index, p);
        continue;
      }
      for (std::uint32_t k = node.begin; k < node.end; ++k) {
        const std::uint32_t j = tree.items()[k];
        const double* q = at(j);
        Vec u{0, 0, 0};
        for (int a = 0; a < d; ++a) u[a] = (q[a] + shift[a]) - p[a];
        // The cell only shrinks: a point that cannot cut it now never will.
        if (nn2 < std::numeric_limits<double>::infinity() && !cell.box_may_cut(u, u)) continue;
        push({dot(u, u), u, std::uint64_t{j} << shift_bits | shift_index});
      }
    }
    site_r2[s] = cell.max_radius2(&site_where[s]);
    site_nn2[s] = copies[s] > 1 ? 0.0 : nn2;
    site_volume[s] = cell.volume();
  }

  if (nearest) nearest->assign(n, std::numeric_limits<double>::infinity());
  double best2 = 0;
  double total_volume = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint32_t s = site_of[i];
    if (site_r2[s] > best2) {
      best2 = site_r2[s];
      if (center) {
        const double* p = at(static_cast<std::uint32_t>(i));
        for (int a = 0; a < 3; ++a) {
          double x = a < d ? p[a] + site_where[s][a] : 0.0;
          if (a < d) x -= points.extent[a] * std::floor(x / points.extent[a]);
          (*center)[a] = x;
        }
      }
    }
    total_volume += site_volume[s];
    if (nearest) (*nearest)[i] = std::sqrt(site_nn2[s]);
  }
  if (volume) *volume = total_volume;
  return std::sqrt(best2);
}

}  // namespace pdsgen::analyze
