// quickhull-lab exact reference: the convex hull of the INPUT points (doubles taken as exact
// rationals), its faces as maximal coplanar polygons of input indices (CCW seen from outside),
// and its face planes rounded from exact values.
//
// Why this shape (DESIGN.md section 5, measured on CGAL 5.5.1):
//  * convex_hull_3 into a Surface_mesh picks Convex_hull_traits_3 with exact (filtered) predicates.
//    The triangle-soup overload uses plain Epick constructions and crashed on a rotated grid.
//  * The collinear branch of convex_hull_3 keeps the first point and the one farthest from it, not
//    the two extremes, so dimensions 0, 1 and 2 are decided and built here with exact predicates.
//  * Coplanar hull triangles are merged with the exact orientation predicate, so a face of the
//    reference is a maximal planar facet and its vertices are the true extreme points.
//  * convex_hull_3 counts a facet as visible from a point in its plane (find_visible_set tests
//    !has_on_positive_side), so every point added on the rim of an exactly planar face re-fans
//    that whole face: quadratic in the rim. 8,000 points on an exact circle and an apex took
//    8.2 s; a 98,912-point torus (rings of 12,364 exactly planar points) 90 s. A Delaunay
//    triangulation (exact predicates, symbolic perturbation) has no such case (0.08 s and 0.8 s),
//    and its boundary is the same exact hull, triangulated with every boundary point a vertex
//    (the merge below drops what is not extreme). But it is 2x slower on spheres and 5-15x on
//    prisms and cube surfaces, so it only runs when a sample's hull predicts a large planar rim
//    (planar_rim_estimate); convex_hull_3 does the rest, after an exact interior_filter.
//
// Everything is one translation unit on purpose: compiling Convex_hull_3 costs ~35 s and 1.4 GB.
// Licence: this file links CGAL's Convex_hull_3 (GPL-3.0-or-later).
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Exact_rational.h>
#include <CGAL/Interval_nt.h>
#include <CGAL/Delaunay_triangulation_3.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/convex_hull_3.h>
#include <CGAL/convex_hull_3_to_face_graph.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <string>
#include <vector>

namespace py = pybind11;

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using P3 = K::Point_3;
using P2 = K::Point_2;
using Mesh = CGAL::Surface_mesh<P3>;
using Q = CGAL::Exact_rational;

enum class Status { ok, bad_input, cgal_error };

// How the 3-D hull is built (all give the same exact hull; tests compare them):
//  automatic  convex_hull_3, but from kFilterMin points after interior_filter, and from
//             kRimSample points a Delaunay triangulation when planar_rim_estimate reaches
//             kRimDelaunay;
//  quickhull  convex_hull_3 on every unique point (no filter);
//  delaunay   a Delaunay triangulation of every unique point (no filter).
enum class Method { automatic, quickhull, delaunay };

// convex_hull_3 costs ~1.3e-7 s x rim^2 on a planar rim (measured, see above): 30 ms at 512.
constexpr double kRimDelaunay = 512;
// The sample planar_rim_estimate builds a hull of: its own worst case is ~8 ms.
constexpr size_t kRimSample = 256;
// Below this many points interior_filter saves less than it costs.
constexpr size_t kFilterMin = 4096;

struct ExactResult {
  Status status = Status::ok;
  std::string message;
  int dimension = -1;
  std::vector<int32_t> vertex_ids;           // sorted unique input indices
  std::vector<int32_t> face_offsets{0};      // CSR: face f is face_index[off[f]:off[f+1]]
  std::vector<int32_t> face_index;
  std::vector<std::array<double, 4>> planes; // unit outward n, d with n.x = d
  double seconds_cgal = 0;                   // time inside CGAL's hull or triangulation
  std::string method;                        // what built the 3-D hull: "quickhull", "delaunay"
  int64_t filtered = 0;                      // points interior_filter proved interior
};

namespace {

// Lexicographic order of doubles; equal coordinates (including -0.0 == 0.0) are one point.
struct Lex {
  const std::vector<P3>* p;
  bool operator()(int32_t a, int32_t b) const {
    const P3& u = (*p)[a];
    const P3& v = (*p)[b];
    if (u.x() != v.x()) return u.x() < v.x();
    if (u.y() != v.y()) return u.y() < v.y();
    if (u.z() != v.z()) return u.z() < v.z();
    return a < b;  // stable: the smallest input index represents a set of duplicates
  }
};

bool same(const P3& u, const P3& v) { return u.x() == v.x() && u.y() == v.y() && u.z() == v.z(); }

// Plane through a, b, c (not collinear) with the normal (b-a)x(c-a), rounded once from exact
// values: n is within a few ulps of the true unit normal and d within a few ulps of |d|.
// Interval arithmetic first (cheap, and enough whenever the intervals come out tight relative to
// the normal's length); exact rationals only when it is not (nearly degenerate triangles).
std::array<double, 4> exact_plane(const P3& a, const P3& b, const P3& c) {
  {
    using I = CGAL::Interval_nt<false>;  // rounding mode set once by the guard below
    CGAL::Protect_FPU_rounding<true> guard;
    const I ax(a.x()), ay(a.y()), az(a.z());
    const I ux = I(b.x()) - ax, uy = I(b.y()) - ay, uz = I(b.z()) - az;
    const I vx = I(c.x()) - ax, vy = I(c.y()) - ay, vz = I(c.z()) - az;
    const I nx = uy * vz - uz * vy, ny = uz * vx - ux * vz, nz = ux * vy - uy * vx;
    const I d = nx * ax + ny * ay + nz * az;
    const I n2 = nx * nx + ny * ny + nz * nz;
    const double len = std::sqrt(n2.inf());
    const double scale_d = len * (std::abs(a.x()) + std::abs(a.y()) + std::abs(a.z()));
    const double tight = 16.0 * std::numeric_limits<double>::epsilon();  // a few ulps is all we need
    if (len > 0 && nx.sup() - nx.inf() <= tight * len && ny.sup() - ny.inf() <= tight * len &&
        nz.sup() - nz.inf() <= tight * len && d.sup() - d.inf() <= tight * scale_d &&
        n2.sup() - n2.inf() <= tight * n2.inf()) {
      CGAL::Protect_FPU_rounding<false> nearest;  // back to round-to-nearest for the final divisions
      const double l = std::sqrt(0.5 * (n2.inf() + n2.sup()));
      return {0.5 * (nx.inf() + nx.sup()) / l, 0.5 * (ny.inf() + ny.sup()) / l,
              0.5 * (nz.inf() + nz.sup()) / l, 0.5 * (d.inf() + d.sup()) / l};
    }
  }
  const Q ax(a.x()), ay(a.y()), az(a.z());
  const Q ux = Q(b.x()) - ax, uy = Q(b.y()) - ay, uz = Q(b.z()) - az;
  const Q vx = Q(c.x()) - ax, vy = Q(c.y()) - ay, vz = Q(c.z()) - az;
  const Q nx = uy * vz - uz * vy, ny = uz * vx - ux * vz, nz = ux * vy - uy * vx;
  const Q d = nx * ax + ny * ay + nz * az;
  const double len = std::sqrt(CGAL::to_double(nx * nx + ny * ny + nz * nz));
  return {CGAL::to_double(nx) / len, CGAL::to_double(ny) / len, CGAL::to_double(nz) / len,
          CGAL::to_double(d) / len};
}

void push_face(ExactResult& r, const std::vector<int32_t>& poly) {
  r.face_index.insert(r.face_index.end(), poly.begin(), poly.end());
  r.face_offsets.push_back(static_cast<int32_t>(r.face_index.size()));
}

// Exact 2-D hull of coplanar points (Andrew's monotone chain, Computational Geometry: Algorithms
// and Applications, de Berg et al., ch. 1) on the axis projection that keeps the plane
// non-degenerate; only strict turns are kept, so collinear boundary points are not vertices.
std::vector<int32_t> hull_2d(const std::vector<P3>& pts, std::vector<int32_t> ids, int drop) {
  auto proj = [&](int32_t i) {
    const P3& p = pts[i];
    if (drop == 0) return P2(p.y(), p.z());
    if (drop == 1) return P2(p.z(), p.x());
    return P2(p.x(), p.y());
  };
  std::sort(ids.begin(), ids.end(), [&](int32_t a, int32_t b) {
    const P2 u = proj(a), v = proj(b);
    if (u.x() != v.x()) return u.x() < v.x();
    return u.y() < v.y();
  });
  std::vector<int32_t> h(2 * ids.size() + 1);
  size_t k = 0;
  for (size_t i = 0; i < ids.size(); ++i) {
    while (k >= 2 && CGAL::orientation(proj(h[k - 2]), proj(h[k - 1]), proj(ids[i])) != CGAL::LEFT_TURN) --k;
    h[k++] = ids[i];
  }
  for (size_t i = ids.size() - 1, t = k + 1; i-- > 0;) {
    while (k >= t && CGAL::orientation(proj(h[k - 2]), proj(h[k - 1]), proj(ids[i])) != CGAL::LEFT_TURN) --k;
    h[k++] = ids[i];
  }
  h.resize(k - 1);  // the last point repeats the first
  return h;
}

struct UnionFind {
  std::vector<int32_t> parent;
  explicit UnionFind(size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int32_t find(int32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  }
  void unite(int32_t a, int32_t b) { parent[find(a)] = find(b); }
};

// Groups of triangles of a closed hull mesh joined across exactly coplanar edges: the hull's
// planar facets.
UnionFind coplanar_groups(const Mesh& m) {
  UnionFind uf(m.number_of_faces());
  for (auto e : m.edges()) {
    auto h = m.halfedge(e), o = m.opposite(h);
    const P3& a = m.point(m.source(h));
    const P3& b = m.point(m.target(h));
    const P3& c = m.point(m.target(m.next(h)));
    const P3& d = m.point(m.target(m.next(o)));
    if (CGAL::orientation(a, b, c, d) == CGAL::COPLANAR) uf.unite(m.face(h).idx(), m.face(o).idx());
  }
  return uf;
}

// How many corners the largest exactly planar polygon facet of the hull has, estimated from the
// hull of kRimSample points drawn with a fixed seed (a strided sample can fall on one ring of a
// grid-ordered input). Take the sample hull's facet with the most corners c (boundary points
// not collinear with their neighbours) and the p sample points in its plane. Points on a ring
// are all corners (c = p; a torus): the input's ring has ~c / rate points. Points filling a
// planar face mostly are not, and its corners do not grow with the sample (a cube surface's
// 35-corner face: 12 of 52 sample points are corners). The estimate c (c/p)^2 / rate follows
// the first and stays small for the second. Triangles do not count: in a sample of generic
// input every facet is one. A flat sample (no closed hull) means nearly every point is on one
// planar rim.
double planar_rim_estimate(const std::vector<P3>& up) {
  if (up.size() <= 3) return 0;
  std::vector<P3> s;
  if (up.size() <= kRimSample) {
    s = up;
  } else {
    uint64_t x = 0x9E3779B97F4A7C15ull;  // splitmix64: the same sample on every platform
    for (size_t i = 0; i < kRimSample; ++i) {
      uint64_t z = (x += 0x9E3779B97F4A7C15ull);
      z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
      z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
      s.push_back(up[(z ^ (z >> 31)) % up.size()]);
    }
  }
  Mesh m;
  CGAL::convex_hull_3(s.begin(), s.end(), m);
  if (m.number_of_faces() < 4 || !CGAL::is_closed(m)) return double(up.size());
  UnionFind uf = coplanar_groups(m);
  std::vector<int32_t> corners(m.number_of_faces(), 0);
  for (auto h : m.halfedges()) {
    // h's target is a corner of its facet when h and the next boundary edge turn
    const int32_t g = uf.find(m.face(h).idx());
    if (g == uf.find(m.face(m.opposite(h)).idx())) continue;
    auto n = m.next(h);
    while (uf.find(m.face(m.opposite(n)).idx()) == g) n = m.next(m.opposite(n));
    if (!CGAL::collinear(m.point(m.source(h)), m.point(m.target(h)), m.point(m.target(n)))) ++corners[g];
  }
  const auto best = std::max_element(corners.begin(), corners.end());
  const double c = *best;
  if (c <= 3) return 0;
  const auto h = m.halfedge(Mesh::Face_index(static_cast<uint32_t>(best - corners.begin())));
  const P3 &a = m.point(m.source(h)), &b = m.point(m.target(h)), &d = m.point(m.target(m.next(h)));
  double p = 0;
  for (const P3& q : s) p += CGAL::orientation(a, b, d, q) == CGAL::COPLANAR;
  const double convex = c / std::max(p, c);
  return c * convex * convex * double(up.size()) / double(s.size());
}

// Akl-Toussaint thinning (S. G. Akl, G. T. Toussaint, "A fast convex hull algorithm", Information
// Processing Letters 7(5), 1978), exact: the input points extreme in 13 directions (axes, face
// and body diagonals, both ways) span a polytope Q inside the hull; a point strictly inside Q is
// strictly inside the hull, so it is neither a vertex nor on the boundary, and is dropped. Points
// on Q's boundary are kept. Strictness is decided by CGAL's exact orientation predicate against
// each facet of Q, so the hull of what is kept is the hull of the input, exactly. The argmax in a
// direction is a plain double dot product: any input points give a Q inside the hull.
// Returns false (keep everything) when the extreme points do not span a solid.
bool interior_filter(std::vector<P3>& up) {
  static const int dir[13][3] = {{1, 0, 0},  {0, 1, 0},  {0, 0, 1},  {1, 1, 0},  {1, -1, 0},
                                 {1, 0, 1},  {1, 0, -1}, {0, 1, 1},  {0, 1, -1}, {1, 1, 1},
                                 {1, 1, -1}, {1, -1, 1}, {-1, 1, 1}};
  double lo[3] = {up[0].x(), up[0].y(), up[0].z()}, hi[3] = {lo[0], lo[1], lo[2]};
  for (const P3& p : up)
    for (int k = 0; k < 3; ++k) lo[k] = std::min(lo[k], p[k]), hi[k] = std::max(hi[k], p[k]);
  const double c[3] = {0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1]), 0.5 * (lo[2] + hi[2])};
  std::vector<size_t> sel;
  for (const auto& d : dir) {
    size_t imax = 0, imin = 0;
    double bmax = -std::numeric_limits<double>::infinity(), bmin = -bmax;
    for (size_t i = 0; i < up.size(); ++i) {
      const double s = d[0] * (up[i].x() - c[0]) + d[1] * (up[i].y() - c[1]) + d[2] * (up[i].z() - c[2]);
      if (s > bmax) bmax = s, imax = i;
      if (s < bmin) bmin = s, imin = i;
    }
    sel.push_back(imax);
    sel.push_back(imin);
  }
  std::sort(sel.begin(), sel.end());
  sel.erase(std::unique(sel.begin(), sel.end()), sel.end());
  if (sel.size() < 4) return false;
  std::vector<P3> q;
  for (size_t i : sel) q.push_back(up[i]);
  Mesh m;
  CGAL::convex_hull_3(q.begin(), q.end(), m);
  if (m.number_of_faces() < 4 || !CGAL::is_closed(m)) return false;  // Q is flat: no interior
  struct Facet { P3 a, b, c; CGAL::Orientation inner; };
  std::vector<Facet> facets;
  for (auto f : m.faces()) {
    auto h = m.halfedge(f);
    Facet t{m.point(m.source(h)), m.point(m.target(h)), m.point(m.target(m.next(h))), CGAL::COPLANAR};
    for (const P3& v : q)  // Q is a solid, so some vertex of Q is off each facet's plane
      if ((t.inner = CGAL::orientation(t.a, t.b, t.c, v)) != CGAL::COPLANAR) break;
    if (t.inner == CGAL::COPLANAR) return false;
    facets.push_back(t);
  }
  size_t kept = 0;
  for (size_t i = 0; i < up.size(); ++i) {
    bool inside = true;
    for (const Facet& t : facets)
      if (CGAL::orientation(t.a, t.b, t.c, up[i]) != t.inner) { inside = false; break; }
    if (!inside) up[kept++] = up[i];
  }
  up.resize(kept);
  return true;
}

void hull_3d(const std::vector<P3>& pts, const std::vector<int32_t>& uniq, Method method,
             ExactResult& r) {
  std::vector<P3> up;
  up.reserve(uniq.size());
  for (int32_t i : uniq) up.push_back(pts[i]);
  Mesh m;
  const auto t0 = std::chrono::steady_clock::now();
  if (method == Method::automatic) {
    // small inputs: convex_hull_3 at once (its planar-rim worst case is a few ms there)
    method = Method::quickhull;
    if (up.size() > kRimSample) {
      if (up.size() >= kFilterMin) interior_filter(up);
      r.filtered = static_cast<int64_t>(uniq.size() - up.size());
      if (planar_rim_estimate(up) >= kRimDelaunay) method = Method::delaunay;
    }
  }
  if (method == Method::quickhull) {
    r.method = "quickhull";
    CGAL::convex_hull_3(up.begin(), up.end(), m);
  } else {
    r.method = "delaunay";
    const CGAL::Delaunay_triangulation_3<K> dt(up.begin(), up.end());
    if (dt.dimension() != 3) {
      r.status = Status::cgal_error;
      r.message = "Delaunay triangulation of solid input is not 3-dimensional";
      return;
    }
    CGAL::convex_hull_3_to_face_graph(dt, m);
  }
  r.seconds_cgal = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  // Mesh vertex -> input index: the mesh holds copies of the unique points, so an exact binary
  // search in the lexicographically sorted `uniq` finds each one.
  std::vector<int32_t> vid(m.number_of_vertices(), -1);
  for (auto v : m.vertices()) {
    const P3& p = m.point(v);
    auto it = std::lower_bound(uniq.begin(), uniq.end(), -1, [&](int32_t a, int32_t) {
      const P3& u = pts[a];
      if (u.x() != p.x()) return u.x() < p.x();
      if (u.y() != p.y()) return u.y() < p.y();
      return u.z() < p.z();
    });
    if (it == uniq.end() || !same(pts[*it], p)) {
      r.status = Status::cgal_error;
      r.message = "CGAL returned a hull vertex that is not an input point";
      return;
    }
    vid[v.idx()] = *it;
  }

  // Merge triangles across exactly coplanar edges.
  UnionFind uf = coplanar_groups(m);
  // Boundary half-edges of each merged group, keyed by their source vertex: a facet of a convex
  // polytope is a convex polygon, so each of its vertices starts exactly one boundary edge.
  std::vector<std::vector<std::pair<int32_t, Mesh::Halfedge_index>>> bnd(m.number_of_faces());
  for (auto h : m.halfedges()) {
    if (m.is_border(h)) continue;
    int32_t g = uf.find(m.face(h).idx());
    int32_t go = uf.find(m.face(m.opposite(h)).idx());
    if (g != go) bnd[g].push_back({static_cast<int32_t>(m.source(h).idx()), h});
  }
  std::vector<int32_t> poly, clean;
  std::vector<int32_t> next_of(m.number_of_vertices(), -1);
  for (size_t g = 0; g < bnd.size(); ++g) {
    if (bnd[g].empty()) continue;
    for (auto& [s, h] : bnd[g]) next_of[s] = static_cast<int32_t>(m.target(h).idx());
    poly.clear();
    int32_t start = bnd[g][0].first, v = start;
    do {
      poly.push_back(v);
      v = next_of[v];
    } while (v != start && v >= 0 && poly.size() <= bnd[g].size());
    for (auto& [s, h] : bnd[g]) next_of[s] = -1;
    if (v != start || poly.size() != bnd[g].size()) {
      r.status = Status::cgal_error;
      r.message = "merged coplanar facet has a broken boundary";
      return;
    }
    // Drop vertices lying on a straight part of the boundary (exactly collinear neighbours):
    // they are not extreme points.
    clean.clear();
    const size_t n = poly.size();
    for (size_t i = 0; i < n; ++i) {
      const P3& a = m.point(Mesh::Vertex_index(poly[(i + n - 1) % n]));
      const P3& b = m.point(Mesh::Vertex_index(poly[i]));
      const P3& c = m.point(Mesh::Vertex_index(poly[(i + 1) % n]));
      if (!CGAL::collinear(a, b, c)) clean.push_back(poly[i]);
    }
    if (clean.size() < 3) {
      r.status = Status::cgal_error;
      r.message = "merged coplanar facet has fewer than 3 corners";
      return;
    }
    r.planes.push_back(exact_plane(m.point(Mesh::Vertex_index(clean[0])),
                                   m.point(Mesh::Vertex_index(clean[1])),
                                   m.point(Mesh::Vertex_index(clean[2]))));
    for (auto& x : clean) x = vid[x];
    push_face(r, clean);
  }
  r.vertex_ids = r.face_index;
  std::sort(r.vertex_ids.begin(), r.vertex_ids.end());
  r.vertex_ids.erase(std::unique(r.vertex_ids.begin(), r.vertex_ids.end()), r.vertex_ids.end());
}

}  // namespace

ExactResult exact_hull(const std::vector<P3>& pts, Method method) {
  ExactResult r;
  const int32_t n = static_cast<int32_t>(pts.size());
  if (n == 0) {
    r.status = Status::bad_input;
    r.message = "points: need at least one point";
    return r;
  }
  for (const auto& p : pts) {
    if (!std::isfinite(p.x()) || !std::isfinite(p.y()) || !std::isfinite(p.z())) {
      r.status = Status::bad_input;
      r.message = "points: NaN or infinite coordinate";
      return r;
    }
  }
  std::vector<int32_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), Lex{&pts});
  std::vector<int32_t> uniq;
  for (int32_t i : order)
    if (uniq.empty() || !same(pts[uniq.back()], pts[i])) uniq.push_back(i);

  if (uniq.size() == 1) {
    r.dimension = 0;
    r.vertex_ids = {uniq[0]};
    return r;
  }
  const P3 &p0 = pts[uniq[0]], &p1 = pts[uniq[1]];
  int32_t q = -1, s = -1;
  for (int32_t i : uniq)
    if (!CGAL::collinear(p0, p1, pts[i])) { q = i; break; }
  if (q < 0) {
    // Collinear: lexicographic order is monotone along a line, so the extremes are first and last.
    r.dimension = 1;
    r.vertex_ids = {uniq.front(), uniq.back()};
    std::sort(r.vertex_ids.begin(), r.vertex_ids.end());
    return r;
  }
  for (int32_t i : uniq)
    if (!CGAL::coplanar(p0, p1, pts[q], pts[i])) { s = i; break; }
  if (s < 0) {
    r.dimension = 2;
    int drop = 2;
    for (int k = 0; k < 3; ++k) {
      auto pr = [&](const P3& p) {
        if (k == 0) return P2(p.y(), p.z());
        if (k == 1) return P2(p.z(), p.x());
        return P2(p.x(), p.y());
      };
      if (!CGAL::collinear(pr(p0), pr(p1), pr(pts[q]))) { drop = k; break; }
    }
    std::vector<int32_t> poly = hull_2d(pts, uniq, drop);
    if (poly.size() < 3) {
      r.status = Status::cgal_error;
      r.message = "coplanar hull has fewer than 3 corners";
      return r;
    }
    // Two-sided: the polygon and its reverse, each with its own outward plane.
    auto pl = exact_plane(pts[poly[0]], pts[poly[1]], pts[poly[2]]);
    push_face(r, poly);
    r.planes.push_back(pl);
    std::vector<int32_t> rev(poly.rbegin(), poly.rend());
    push_face(r, rev);
    r.planes.push_back({-pl[0], -pl[1], -pl[2], -pl[3]});
    r.vertex_ids = poly;
    std::sort(r.vertex_ids.begin(), r.vertex_ids.end());
    return r;
  }
  r.dimension = 3;
  try {
    hull_3d(pts, uniq, method, r);
  } catch (const std::exception& e) {
    r.status = Status::cgal_error;
    r.message = std::string("CGAL: ") + e.what();
  }
  return r;
}

// max_f (n_f . q - d_f) per query: the dense kernel behind the containment oracles. Plain double
// arithmetic (same rounding as numpy's), a cache-friendly loop instead of an (Q, F) temporary.
void max_plane_distance(const double* q, size_t nq, const double* pl, size_t np, double* out) {
  for (size_t i = 0; i < nq; ++i) {
    const double x = q[3 * i], y = q[3 * i + 1], z = q[3 * i + 2];
    double best = -std::numeric_limits<double>::infinity();
    for (size_t f = 0; f < np; ++f) {
      const double* p = pl + 4 * f;
      const double s = p[0] * x + p[1] * y + p[2] * z - p[3];
      best = s > best ? s : best;
    }
    out[i] = best;
  }
}

// The same maximum over a candidate subset of planes per query: the faces incident to each of the
// query's k nearest polytope vertices (vertex -> faces in CSR form). Used on big hulls, where the
// dense loop is O(Q * F).
void max_plane_distance_near(const double* q, size_t nq, const double* pl, const int64_t* nb, size_t k,
                             const int64_t* off, const int64_t* faces, double* out) {
  for (size_t i = 0; i < nq; ++i) {
    const double x = q[3 * i], y = q[3 * i + 1], z = q[3 * i + 2];
    double best = -std::numeric_limits<double>::infinity();
    for (size_t j = 0; j < k; ++j) {
      const int64_t v = nb[i * k + j];
      for (int64_t t = off[v]; t < off[v + 1]; ++t) {
        const double* p = pl + 4 * faces[t];
        const double s = p[0] * x + p[1] * y + p[2] * z - p[3];
        best = s > best ? s : best;
      }
    }
    out[i] = best;
  }
}

// Planes of the faces of a hull under test. A face whose corners are all exactly coplanar (every
// triangle; every polygon of an exact or exactly merged hull) gets its exact plane, rounded once:
// float fits (Newell) of such faces are ill-conditioned when they are slivers, and exact hulls of
// rounded inputs have many slivers (a rotated grid's edge lines become faces ~1e-15 wide).
// The plane is through corners 0, j, k in polygon order (j: farthest from corner 0, k: largest
// triangle with them), which orients it like the polygon when the polygon is convex.
// exact[f] = 0 when the face is not exactly planar or its corners are collinear: the caller keeps
// its float fit.
void exact_face_planes(const std::vector<P3>& pts, const int64_t* flat, const int64_t* off, size_t nf,
                       double* planes, uint8_t* exact) {
  for (size_t f = 0; f < nf; ++f) {
    exact[f] = 0;
    const int64_t s = off[f], e = off[f + 1];
    if (e - s < 3) continue;
    const P3& a = pts[flat[s]];
    int64_t j = s + 1;
    double best = -1;
    for (int64_t t = s + 1; t < e; ++t) {
      const double d = CGAL::squared_distance(a, pts[flat[t]]);
      if (d > best) best = d, j = t;
    }
    const P3& b = pts[flat[j]];
    int64_t k = -1;
    best = -1;
    for (int64_t t = s + 1; t < e; ++t) {
      if (t == j) continue;
      const auto c = CGAL::cross_product(b - a, pts[flat[t]] - a);
      const double d = c.squared_length();
      if (d > best) best = d, k = t;
    }
    if (k < 0) continue;
    const P3& c = pts[flat[k]];
    if (CGAL::collinear(a, b, c)) continue;
    bool planar = true;  // a triangle is; other corners are tested exactly
    for (int64_t t = s + 1; t < e && planar && e - s > 3; ++t)
      if (t != j && t != k) planar = CGAL::orientation(a, b, c, pts[flat[t]]) == CGAL::COPLANAR;
    if (!planar) continue;
    const auto pl = j < k ? exact_plane(a, b, c) : exact_plane(a, c, b);
    for (int q = 0; q < 4; ++q) planes[4 * f + q] = pl[q];
    exact[f] = 1;
  }
}

PYBIND11_MODULE(_cgal, m) {
  m.doc() = "quickhull-lab exact reference: CGAL convex_hull_3 or Delaunay_triangulation_3, exact predicates";
  m.def(
      "exact_hull",
      [](py::array_t<double, py::array::c_style | py::array::forcecast> a, const std::string& how) {
        if (a.ndim() != 2 || a.shape(1) != 3)
          throw py::value_error("points: expected an (N, 3) array");
        Method method;
        if (how == "auto") method = Method::automatic;
        else if (how == "quickhull") method = Method::quickhull;
        else if (how == "delaunay") method = Method::delaunay;
        else throw py::value_error("method: expected 'auto', 'quickhull' or 'delaunay', got '" + how + "'");
        if (a.shape(0) > INT32_MAX) throw py::value_error("points: too many points for int32 ids");
        std::vector<P3> pts;
        pts.reserve(a.shape(0));
        auto u = a.unchecked<2>();
        for (py::ssize_t i = 0; i < a.shape(0); ++i) pts.emplace_back(u(i, 0), u(i, 1), u(i, 2));
        ExactResult r;
        {
          py::gil_scoped_release release;  // the hull is pure C++; let other threads run
          r = exact_hull(pts, method);
        }
        if (r.status == Status::bad_input) throw py::value_error(r.message);
        if (r.status != Status::ok) throw std::runtime_error(r.message);
        py::dict out;
        out["dimension"] = r.dimension;
        out["vertex_ids"] = py::array_t<int32_t>(r.vertex_ids.size(), r.vertex_ids.data());
        out["face_offsets"] = py::array_t<int32_t>(r.face_offsets.size(), r.face_offsets.data());
        out["face_index"] = py::array_t<int32_t>(r.face_index.size(), r.face_index.data());
        py::array_t<double> planes({static_cast<py::ssize_t>(r.planes.size()), py::ssize_t(4)});
        auto pw = planes.mutable_unchecked<2>();
        for (size_t f = 0; f < r.planes.size(); ++f)
          for (int k = 0; k < 4; ++k) pw(f, k) = r.planes[f][k];
        out["planes"] = planes;
        out["seconds_cgal"] = r.seconds_cgal;
        out["method"] = r.method;
        out["filtered"] = r.filtered;
        return out;
      },
      py::arg("points"), py::arg("method") = "auto",
      "Exact convex hull of (N,3) float64 points: dict(dimension, vertex_ids, face_offsets, "
      "face_index, planes). Faces are maximal coplanar polygons of input indices, CCW from "
      "outside; duplicates map to their smallest index. dimension < 3: 0 -> one id, 1 -> the two "
      "extremes, 2 -> the polygon and its reverse (two-sided). method: 'auto' (thin the input "
      "exactly, then convex_hull_3 or a Delaunay triangulation by size), 'quickhull' or "
      "'delaunay' (either on every point); 'method' and 'filtered' say what ran.");
  m.def(
      "max_plane_distance",
      [](py::array_t<double, py::array::c_style | py::array::forcecast> q,
         py::array_t<double, py::array::c_style | py::array::forcecast> planes) {
        if (q.ndim() != 2 || q.shape(1) != 3) throw py::value_error("query: expected an (Q, 3) array");
        if (planes.ndim() != 2 || planes.shape(1) != 4)
          throw py::value_error("planes: expected an (F, 4) array");
        py::array_t<double> out(q.shape(0));
        const double* qp = q.data();
        const double* pp = planes.data();
        double* op = out.mutable_data();
        const size_t nq = q.shape(0), np_ = planes.shape(0);
        {
          py::gil_scoped_release release;
          max_plane_distance(qp, nq, pp, np_, op);
        }
        return out;
      },
      py::arg("query"), py::arg("planes"),
      "max over planes (n, d) of n.q - d for each query point (-inf when there are no planes).");
  m.def(
      "max_plane_distance_near",
      [](py::array_t<double, py::array::c_style | py::array::forcecast> q,
         py::array_t<double, py::array::c_style | py::array::forcecast> planes,
         py::array_t<int64_t, py::array::c_style | py::array::forcecast> nb,
         py::array_t<int64_t, py::array::c_style | py::array::forcecast> off,
         py::array_t<int64_t, py::array::c_style | py::array::forcecast> faces) {
        if (q.ndim() != 2 || q.shape(1) != 3) throw py::value_error("query: expected an (Q, 3) array");
        if (planes.ndim() != 2 || planes.shape(1) != 4) throw py::value_error("planes: expected (F, 4)");
        if (nb.ndim() != 2 || nb.shape(0) != q.shape(0)) throw py::value_error("nb: expected (Q, k)");
        const int64_t V = off.size() - 1, F = planes.shape(0);
        auto nbv = nb.unchecked<2>();
        for (py::ssize_t i = 0; i < nb.shape(0); ++i)
          for (py::ssize_t j = 0; j < nb.shape(1); ++j)
            if (nbv(i, j) < 0 || nbv(i, j) >= V) throw py::value_error("nb: vertex out of range");
        const int64_t* o = off.data();
        const int64_t* fc = faces.data();
        if (V < 0 || o[V] != faces.size()) throw py::value_error("off/faces: inconsistent CSR");
        for (py::ssize_t t = 0; t < faces.size(); ++t)
          if (fc[t] < 0 || fc[t] >= F) throw py::value_error("faces: plane index out of range");
        py::array_t<double> out(q.shape(0));
        const double* qp = q.data();
        const double* pp = planes.data();
        const int64_t* nbp = nb.data();
        double* op = out.mutable_data();
        const size_t nq = q.shape(0), k = nb.shape(1);
        {
          py::gil_scoped_release release;
          max_plane_distance_near(qp, nq, pp, nbp, k, o, fc, op);
        }
        return out;
      },
      py::arg("query"), py::arg("planes"), py::arg("nb"), py::arg("offsets"), py::arg("faces"),
      "max_plane_distance over the faces of each query's candidate vertices nb (CSR vertex->faces).");
  m.def(
      "exact_face_planes",
      [](py::array_t<double, py::array::c_style | py::array::forcecast> a,
         py::array_t<int64_t, py::array::c_style | py::array::forcecast> flat,
         py::array_t<int64_t, py::array::c_style | py::array::forcecast> off) {
        if (a.ndim() != 2 || a.shape(1) != 3) throw py::value_error("points: expected an (N, 3) array");
        if (off.ndim() != 1 || off.size() < 1) throw py::value_error("offsets: expected (F + 1,)");
        const int64_t n = a.shape(0), m = flat.size();
        const int64_t* o = off.data();
        const int64_t* fl = flat.data();
        const size_t nf = off.size() - 1;
        if (o[0] != 0 || o[nf] != m) throw py::value_error("offsets: inconsistent with flat");
        for (size_t f = 0; f < nf; ++f)
          if (o[f + 1] < o[f]) throw py::value_error("offsets: not increasing");
        for (int64_t t = 0; t < m; ++t)
          if (fl[t] < 0 || fl[t] >= n) throw py::value_error("flat: index out of range");
        std::vector<P3> pts;
        pts.reserve(n);
        auto u = a.unchecked<2>();
        for (int64_t i = 0; i < n; ++i) pts.emplace_back(u(i, 0), u(i, 1), u(i, 2));
        py::array_t<double> planes({static_cast<py::ssize_t>(nf), py::ssize_t(4)});
        py::array_t<uint8_t> exact(nf);
        double* pp = planes.mutable_data();
        uint8_t* ep = exact.mutable_data();
        {
          py::gil_scoped_release release;
          exact_face_planes(pts, fl, o, nf, pp, ep);
        }
        return py::make_tuple(planes, exact);
      },
      py::arg("points"), py::arg("flat"), py::arg("offsets"),
      "Exact planes (F, 4) of exactly planar faces and a flag per face (0: keep a float fit).");
}
