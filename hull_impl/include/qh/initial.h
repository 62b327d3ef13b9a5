// Initial hull (the talk, "Quickhull 2D/3D: Initial Hull"): the extreme points along each
// cardinal axis; of those the pair farthest apart; the point farthest from the line through them;
// the point farthest from the plane of those three; a tetrahedron. The same search detects
// degenerate input: all points within eps of one point (dimension 0), of a line (1) or of a plane
// (2). With `exact` (eps = 0) "within" means exactly, decided by exact orient3d for the plane.
#pragma once
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "classify.h"
#include "mesh.h"
#include "newell.h"

namespace qh {

struct InitialResult {
  int dimension = 3;
  std::vector<int32_t> ids;  // degenerate: extreme points of the lower-dimensional hull (in order for 2D)
  int32_t faces[4] = {-1, -1, -1, -1};
};

// Convex polygon (CCW seen from +n) of points projected on the plane through a with normal n;
// Andrew's monotone chain in double; exactly collinear boundary points are dropped.
template <class T>
std::vector<int32_t> polygon_2d(const State<T>& S, Vec3<double> a, Vec3<double> n, Vec3<double> u) {
  const Vec3<double> w = cross(n, u);
  struct P { double x, y; int32_t i; };
  std::vector<P> q(S.n);
  for (int32_t i = 0; i < S.n; ++i) {
    Vec3<double> d = convert<double>(S.p[i]) - a;
    q[i] = {dot(d, u), dot(d, w), i};
  }
  std::sort(q.begin(), q.end(), [](const P& l, const P& r) { return l.x < r.x || (l.x == r.x && l.y < r.y); });
  q.erase(std::unique(q.begin(), q.end(), [](const P& l, const P& r) { return l.x == r.x && l.y == r.y; }), q.end());
  if (q.size() < 3) {
    std::vector<int32_t> r;
    for (auto& x : q) r.push_back(x.i);
    return r;
  }
  // pop the middle point when it is not more than eps outside the chord (fat 2D convexity)
  const double eps = double(S.eps);
  auto crs = [eps](const P& o, const P& a2, const P& b) {
    const double c = (a2.x - o.x) * (b.y - o.y) - (a2.y - o.y) * (b.x - o.x);
    return c - eps * std::hypot(b.x - o.x, b.y - o.y);
  };
  std::vector<P> h(2 * q.size());
  size_t k = 0;
  for (size_t i = 0; i < q.size(); ++i) {
    while (k >= 2 && crs(h[k - 2], h[k - 1], q[i]) <= 0) --k;
    h[k++] = q[i];
  }
  for (size_t i = q.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && crs(h[k - 2], h[k - 1], q[i - 1]) <= 0) --k;
    h[k++] = q[i - 1];
  }
  std::vector<int32_t> r;
  for (size_t i = 0; i + 1 < k; ++i) r.push_back(h[i].i);
  return r;
}

// `exact`: the same polygon for exactly coplanar input, from the original doubles. Dropping the
// coordinate of the normal's largest component projects exactly (CGAL's reference does the
// same), lexicographic order is exact, and the turn test is the sign of the exactly rounded 2-D
// cross product; strictly convex corners only. polygon_2d's projection onto a rounded basis lost
// a corner an ulp from another (fuzz: duplicates, two of three points an ulp apart: an outline of 2).
template <class T>
std::vector<int32_t> polygon_2d_exact(const State<T>& S, Vec3<double> n) {
  const double an[3] = {std::fabs(n.x), std::fabs(n.y), std::fabs(n.z)};
  const int drop = an[0] >= an[1] && an[0] >= an[2] ? 0 : (an[1] >= an[2] ? 1 : 2);
  const int iu = (drop + 1) % 3, iv = (drop + 2) % 3;  // (u, v, drop) is a right-handed frame
  const double nd = drop == 0 ? n.x : (drop == 1 ? n.y : n.z);
  struct P { double x, y; int32_t i; };
  std::vector<P> q(S.n);
  for (int32_t i = 0; i < S.n; ++i) q[i] = {S.pd[3 * size_t(i) + iu], S.pd[3 * size_t(i) + iv], i};
  std::sort(q.begin(), q.end(), [](const P& l, const P& r) { return l.x < r.x || (l.x == r.x && l.y < r.y); });
  q.erase(std::unique(q.begin(), q.end(), [](const P& l, const P& r) { return l.x == r.x && l.y == r.y; }), q.end());
  std::vector<int32_t> r;
  if (q.size() < 3) {
    for (auto& x : q) r.push_back(x.i);
    return r;
  }
  auto left = [](const P& o, const P& a2, const P& b) {
    const double O[3] = {o.x, o.y, 0}, A2[3] = {a2.x, a2.y, 0}, B[3] = {b.x, b.y, 0};
    double x[3];
    exact::cross_rounded(O, A2, B, x);
    return x[2] > 0;
  };
  std::vector<P> h(2 * q.size());
  size_t k = 0;
  for (size_t i = 0; i < q.size(); ++i) {
    while (k >= 2 && !left(h[k - 2], h[k - 1], q[i])) --k;
    h[k++] = q[i];
  }
  for (size_t i = q.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && !left(h[k - 2], h[k - 1], q[i - 1])) --k;
    h[k++] = q[i - 1];
  }
  for (size_t i = 0; i + 1 < k; ++i) r.push_back(h[i].i);
  if (nd < 0) std::reverse(r.begin(), r.end());  // CCW seen from +n, as polygon_2d
  return r;
}

template <class T>
int32_t make_triangle(State<T>& S, int32_t i, int32_t j, int32_t k) {
  const int32_t f = S.new_face();
  const int32_t e0 = S.new_edge(), e1 = S.new_edge(), e2 = S.new_edge();
  if (f < 0 || e0 < 0 || e1 < 0 || e2 < 0) return -1;
  S.e_head[e0] = j; S.e_head[e1] = k; S.e_head[e2] = i;  // i->j, j->k, k->i
  S.e_next[e0] = e1; S.e_next[e1] = e2; S.e_next[e2] = e0;
  S.e_prev[e0] = e2; S.e_prev[e1] = e0; S.e_prev[e2] = e1;
  S.e_face[e0] = S.e_face[e1] = S.e_face[e2] = f;
  S.e_twin[e0] = S.e_twin[e1] = S.e_twin[e2] = -1;
  S.f_edge[f] = e0;
  S.f_tri[3 * f] = i; S.f_tri[3 * f + 1] = j; S.f_tri[3 * f + 2] = k;
  if (S.exact) S.f_alive[f] |= kExactPlanar;  // a triangle lies in its own plane
  return f;
}

// Akl-Toussaint throw-away (S. G. Akl, G. T. Toussaint, "A fast convex hull algorithm", IPL 7(5),
// 1978): the extreme points along 13 directions (axes, face and space diagonals) span a polytope
// inside the hull; a point deeper than `margin` inside all of its planes can neither be a hull
// vertex nor end up outside the hull, so it skips the conflict lists entirely. planes: (n, d) in
// working units. A ball around an interior point of the polytope (radius: its distance to the
// nearest shrunken plane) decides most points of a full input with one test instead of one per
// plane.
struct Prefilter {
  std::vector<double> planes;  // k x 4
  double margin = 0;
  double center[3] = {0, 0, 0}, radius = 0;  // inside every plane shrunk by margin
  int32_t ext[6] = {-1, -1, -1, -1, -1, -1};  // axis extremes found by the same scan (or -1)
  bool active() const { return !planes.empty(); }
};

// Calls keep(i) for every point not thrown away by `pre` (every point when it is inactive), in
// index order, until keep returns false; returns false then. Blocks of points in
// structure-of-arrays form, planes in the outer loop: the inner loop is a branch-free multiply-add
// and max the compiler vectorises. Working precision T is enough: the margin (4 eps) dwarfs the
// rounding of one dot product. Deterministic, so the final containment check (quickhull.h) can
// scan again for the same points instead of keeping a flag per point.
template <class T, class Keep>
bool prefilter_scan(const State<T>& S, const Prefilter* pre, Keep keep) {
  const int32_t n = S.n;
  if (!pre || !pre->active()) {
    for (int32_t i = 0; i < n; ++i)
      if (!keep(i)) return false;
    return true;
  }
  constexpr int32_t kBlock = 256;
  T bx[kBlock], by[kBlock], bz[kBlock], mx[kBlock];
  int32_t idx[kBlock];
  const size_t np = pre->planes.size() / 4;
  const T cx = T(pre->center[0]), cy = T(pre->center[1]), cz = T(pre->center[2]);
  // the ball test must never throw away a point the planes would keep: shrink it by far more
  // than the float rounding of a squared distance of points with |x| < 1
  const T r2 = pre->radius > 0 ? T(pre->radius * pre->radius * (1 - 1e-4)) : T(-1);
  const T margin = T(pre->margin);
  for (int32_t i0 = 0; i0 < n; i0 += kBlock) {
    const int32_t m = std::min(kBlock, n - i0);
    int32_t k2 = 0;
    for (int32_t k = 0; k < m; ++k) {  // outside the ball: tested against the planes
      const Vec3<T> q = S.p[i0 + k];
      const T dx = q.x - cx, dy = q.y - cy, dz = q.z - cz;
      idx[k2] = i0 + k;
      bx[k2] = q.x; by[k2] = q.y; bz[k2] = q.z;
      k2 += (dx * dx + dy * dy + dz * dz >= r2) ? 1 : 0;
    }
    for (int32_t k = 0; k < k2; ++k) mx[k] = -std::numeric_limits<T>::infinity();
    for (size_t j = 0; j < np; ++j) {
      const double* pl = &pre->planes[4 * j];
      const T nx = T(pl[0]), ny = T(pl[1]), nz = T(pl[2]), dd = T(pl[3]) - margin;
      for (int32_t k = 0; k < k2; ++k) {
        const T v = nx * bx[k] + ny * by[k] + nz * bz[k] - dd;
        mx[k] = mx[k] > v ? mx[k] : v;
      }
    }
    for (int32_t k = 0; k < k2; ++k)
      if (mx[k] > T(0) && !keep(idx[k])) return false;
  }
  return true;
}

// Appends every point not thrown away by `pre` to the orphan arrays, in index order.
template <class T>
void collect_candidates(State<T>& S, const Prefilter* pre) {
  S.norph = 0;
  prefilter_scan(S, pre, [&S](int32_t i) {
    S.set_orphan(S.norph++, S.p[i], i);
    return true;
  });
  S.count.prefiltered = S.n - S.norph;
}

template <class T>
InitialResult initial_hull(State<T>& S, const Prefilter* pre = nullptr) {
  InitialResult R;
  const int32_t n = S.n;
  const double eps = double(S.eps);
  // extreme points per axis (found by the prefilter's scan when there is one)
  int32_t ext[6] = {0, 0, 0, 0, 0, 0};
  if (pre && pre->ext[0] >= 0) {
    for (int k = 0; k < 6; ++k) ext[k] = pre->ext[k];
  } else {
    for (int32_t i = 1; i < n; ++i) {
      const Vec3<T> q = S.p[i];
      if (q.x < S.p[ext[0]].x) ext[0] = i;
      if (q.x > S.p[ext[1]].x) ext[1] = i;
      if (q.y < S.p[ext[2]].y) ext[2] = i;
      if (q.y > S.p[ext[3]].y) ext[3] = i;
      if (q.z < S.p[ext[4]].z) ext[4] = i;
      if (q.z > S.p[ext[5]].z) ext[5] = i;
    }
  }
  // The points that can matter: the prefilter keeps every hull vertex, and a distance to a line
  // or plane is convex, so its maximum over all points is attained at a kept point (a point
  // strictly inside the polytope cannot attain it unless every distance is zero). Searching
  // the kept points gives the same extremes and the same degenerate verdicts.
  collect_candidates(S, pre);
  const int32_t nc = S.norph;  // candidates: the orphan arrays
  // Coordinates of the searches: the working points. With `exact`, points an ulp apart in double
  // may be one float, so a float verdict "coincident" or "collinear" is checked again on the
  // original doubles (searching them from the start), with exact tests instead of eps.
  bool use_pd = false;
  auto X = [&](int32_t i) -> Vec3<double> {
    if (use_pd) return {S.pd[3 * size_t(i)], S.pd[3 * size_t(i) + 1], S.pd[3 * size_t(i) + 2]};
    return convert<double>(S.p[i]);
  };
  int32_t a = -1, b = -1, c = -1;
  double best = -1, dl2 = 0;
  Vec3<double> A{0, 0, 0}, dir{0, 0, 0};
  int dim = 3;
  for (;;) {
    // farthest pair among the axis extremes
    a = b = ext[0];
    best = -1;
    for (int s = 0; s < 6; ++s)
      for (int t = s + 1; t < 6; ++t) {
        double d2 = length2(X(ext[s]) - X(ext[t]));
        if (d2 > best) { best = d2; a = ext[s]; b = ext[t]; }
      }
    if (use_pd && !(best > 0)) {  // exactly coincident only if every point equals a
      for (int32_t k = 0; k < nc && !(best > 0); ++k) {
        const double d2 = length2(X(S.o_i[k]) - X(a));
        if (d2 > 0) { best = d2; b = S.o_i[k]; }
      }
    }
    dim = std::sqrt(best) > eps ? 3 : 0;
    if (dim == 3) {
      // farthest from the line
      A = X(a);
      dir = X(b) - A;
      dl2 = length2(dir);
      c = -1;
      best = -1;
      for (int32_t k = 0; k < nc; ++k) {
        double d2 = length2(cross((use_pd ? X(S.o_i[k]) : convert<double>(S.orphan_q(k))) - A, dir));
        if (d2 > best) { best = d2; c = S.o_i[k]; }
      }
      bool on_line = !(std::sqrt(best / dl2) > eps);
      if (use_pd) {
        // exactly collinear: the exactly rounded cross product is zero for every point
        auto off_line = [&](int32_t i) {
          double x[3];
          exact::cross_rounded(S.pd + 3 * size_t(a), S.pd + 3 * size_t(b), S.pd + 3 * size_t(i), x);
          return x[0] != 0 || x[1] != 0 || x[2] != 0;
        };
        on_line = !off_line(c);
        for (int32_t k = 0; k < nc && on_line; ++k)
          if (off_line(S.o_i[k])) { c = S.o_i[k]; on_line = false; }
        if (on_line) {  // the segment's true ends along the line
          double lo = INFINITY, hi = -INFINITY;
          for (int32_t k = 0; k < nc; ++k) {
            const double t = dot(X(S.o_i[k]) - A, dir);
            if (t < lo) { lo = t; a = S.o_i[k]; }
            if (t > hi) { hi = t; b = S.o_i[k]; }
          }
        }
      }
      if (on_line) dim = 1;
    }
    if (dim == 3 || !S.exact || use_pd) break;
    use_pd = true;
  }
  if (dim == 0) { R.dimension = 0; R.ids = {std::min(a, b)}; return R; }
  if (dim == 1) {
    R.dimension = 1;
    R.ids = {std::min(a, b), std::max(a, b)};
    return R;
  }
  // farthest from the plane. Its normal is the cross product of the triangle's two shortest
  // sides (newell.h triangle_normal), not (b - a) x (c - a): with c within a few eps of b (two
  // pairs of near-duplicates, fuzz seed 8 talk/float64, 4 points), that product is all
  // cancellation, its direction rounding noise, and b itself then measured 5e11 eps off the
  // plane through it; b was taken as the fourth corner and the "tetrahedron" had a repeated
  // vertex and unmatched twins (final check: twin(twin(e)) != e). For the same reason a, b and
  // c are not candidates for the fourth corner: they lie in the plane by definition.
  const Vec3<double> C = X(c);
  Vec3<double> nn = triangle_normal(A, X(b), C);
  if (S.exact) {
    // c is off the line exactly, but maybe by an ulp: the double cross product can be zero (fuzz:
    // two pairs of duplicates, one an ulp apart, exact: a zero normal, no farthest point d = -1,
    // and an "ok" hull with faces on vertex -1). The exactly rounded one is zero only when the
    // three are collinear; scaled, as it may be subnormal.
    double x[3];
    exact::cross_rounded(S.pd + 3 * size_t(a), S.pd + 3 * size_t(b), S.pd + 3 * size_t(c), x);
    Vec3<double> xn{x[0], x[1], x[2]};
    if (scale_by_max(xn) > 0) nn = xn;
  }
  nn = nn * (1.0 / length(nn));
  int32_t d = -1;
  best = -1;
  for (int32_t k = 0; k < nc; ++k) {
    const int32_t i = S.o_i[k];
    if (i == a || i == b || i == c) continue;
    double h = std::fabs(dot(nn, (use_pd ? X(i) : convert<double>(S.orphan_q(k))) - A));
    if (h > best) { best = h; d = i; }
  }
  bool flat = !(best > eps);
  if (S.exact) {
    flat = true;
    auto side = [&](int32_t i) {
      return exact::orient3d(S.pd + 3 * size_t(a), S.pd + 3 * size_t(b), S.pd + 3 * size_t(c), S.pd + 3 * size_t(i));
    };
    if (d >= 0 && side(d) != 0) flat = false;
    for (int32_t i = 0; i < n && flat; ++i)
      if (side(i) != 0) { d = i; flat = false; }
  }
  if (flat) {
    R.dimension = 2;
    R.ids = S.exact ? polygon_2d_exact(S, nn) : polygon_2d(S, A, nn, dir * (1.0 / std::sqrt(dl2)));
    return R;
  }
  // tetrahedron with d below the CCW triangle (a, b, c)
  bool above = S.exact ? exact::orient3d(S.pd + 3 * size_t(a), S.pd + 3 * size_t(b), S.pd + 3 * size_t(c), S.pd + 3 * size_t(d)) > 0
                       : dot(nn, convert<double>(S.p[d]) - A) > 0;
  if (above) std::swap(b, c);
  R.faces[0] = make_triangle(S, a, b, c);
  R.faces[1] = make_triangle(S, b, a, d);
  R.faces[2] = make_triangle(S, c, b, d);
  R.faces[3] = make_triangle(S, a, c, d);
  for (int k = 0; k < 4; ++k)
    if (R.faces[k] < 0) { R.dimension = -1; return R; }
  // twins: match i->j with j->i among the 12 edges
  for (int k = 0; k < 4; ++k) {
    int32_t e = S.f_edge[R.faces[k]];
    for (int s = 0; s < 3; ++s, e = S.e_next[e]) {
      for (int m = 0; m < 4; ++m) {
        if (m == k) continue;
        int32_t x = S.f_edge[R.faces[m]];
        for (int t = 0; t < 3; ++t, x = S.e_next[x])
          if (S.e_head[x] == S.tail(e) && S.tail(x) == S.e_head[e]) S.e_twin[e] = x;
      }
    }
  }
  for (int k = 0; k < 4; ++k) compute_plane(S, R.faces[k]);
  S.interior = (S.p[a] + S.p[b] + S.p[c] + S.p[d]) * T(0.25);
  S.interior_d[0] = double(S.interior.x); S.interior_d[1] = double(S.interior.y); S.interior_d[2] = double(S.interior.z);
  if (S.pd) {  // exact: the centroid of the original coordinates (float rounding could move it out)
    for (int k = 0; k < 3; ++k)
      S.interior_d[k] = 0.25 * (S.pd[3 * size_t(a) + k] + S.pd[3 * size_t(b) + k] + S.pd[3 * size_t(c) + k] + S.pd[3 * size_t(d) + k]);
    S.tet[0] = a; S.tet[1] = b; S.tet[2] = c; S.tet[3] = d;
    S.interior_strict = false;  // interior_side_exact decides from the vertices while this is false
    bool strict = true;
    for (int k = 0; k < 4 && strict; ++k) {
      const int32_t* t = S.f_tri + 3 * size_t(R.faces[k]);
      strict = exact::orient3d(S.pd + 3 * size_t(t[0]), S.pd + 3 * size_t(t[1]), S.pd + 3 * size_t(t[2]), S.interior_d) < 0;
    }
    S.interior_strict = strict;
  }
  // conflict lists: each remaining point goes to the face it is farthest above; the rest is dropped
  int32_t m = 0;
  for (int32_t k = 0; k < nc; ++k) {
    const int32_t i = S.o_i[k];
    if (i == a || i == b || i == c || i == d) continue;
    S.set_orphan(m++, S.orphan_q(k), i);
  }
  S.norph = m;
  resolve_orphans(S, R.faces, 4);
  return R;
}

}  // namespace qh
