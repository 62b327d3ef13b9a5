// Face planes by Newell's method with a centroid shift.
//
// Newell's normal (the talk, "Face Merging: Newell Plane"; M. E. Newell, via Ericson, Real-Time
// Collision Detection §12.3.1):
//   n_x = sum (y_i - y_{i+1}) (z_i + z_{i+1}),  n_y = sum (z_i - z_{i+1}) (x_i + x_{i+1}),
//   n_z = sum (x_i - x_{i+1}) (y_i + y_{i+1}),  p = (1/N) sum v_i.
// It is a least-squares best fit for non-planar polygons, but in floating point the sums of
// products of large coordinates cancel and the normal can keep only a few digits. As E. Catto
// shows in "A troublesome triangle" (box2d.org blog, 2023), moving the polygon next to the origin
// first restores them; we subtract the centroid before summing. The plane is stored as (n, c):
// unit normal and the centroid it passes through, so distances are n . (x - c) and stay accurate
// for points near the face even far from the origin.
#pragma once
#include <vector>
#include <algorithm>
#include <cmath>
#include <limits>
#include <type_traits>

#include "mesh.h"
#include "predicates.h"

namespace qh {

// One edge a -> b of Newell's sums (the formula above).
template <class U>
inline void newell_step(Vec3<U>& nn, const Vec3<U>& a, const Vec3<U>& b) {
  nn.x += (a.y - b.y) * (a.z + b.z);
  nn.y += (a.z - b.z) * (a.x + b.x);
  nn.z += (a.x - b.x) * (a.y + b.y);
}

// A triangle's unnormalised normal: the cross product of its two shortest edges. Its rounding
// error relative to the result is ~eps_m / sin(angle between them), and the angle between the
// two shortest edges is the largest one, so this is the best-conditioned of the three choices (as
// Jolt's ConvexHullBuilder does). Newell on a triangle equals one of the other choices.
template <class U>
inline Vec3<U> triangle_normal(const Vec3<U>& v0, const Vec3<U>& v1, const Vec3<U>& v2) {
  const Vec3<U> d0 = v1 - v0, d1 = v2 - v1, d2 = v0 - v2;
  const U l0 = length2(d0), l1 = length2(d1), l2 = length2(d2);
  if (l0 >= l1 && l0 >= l2) return cross(d1, d2);  // d0 is the longest
  if (l1 >= l2) return cross(d2, d0);              // d1 is the longest
  return cross(d0, d1);                            // d2 is the longest
}

// Mean of at(v) over the corners v of face f's loop, accumulated as offsets from the first
// corner (see loop_plane for why); k gets the corner count (more than S.ecap: the loop does not
// close, and the mean is then meaningless).
template <class U, class T, class At>
Vec3<U> mean_about(const State<T>& S, int32_t f, int32_t& k, const At& at) {
  const int32_t e0 = S.f_edge[f];
  const Vec3<U> base = at(S.e_head[e0]);
  Vec3<U> sum{0, 0, 0};
  int32_t e = e0;
  k = 0;
  do { sum = sum + (at(S.e_head[e]) - base); ++k; e = S.e_next[e]; } while (e != e0 && k <= S.ecap);
  return base + sum * (U(1) / U(k));
}

// Mean of at(vs[i]) over a vertex list, as offsets from the first (see loop_plane).
template <class U, class At>
Vec3<U> mean_about_list(const int32_t* vs, int32_t k, const At& at) {
  const Vec3<U> base = at(vs[0]);
  Vec3<U> sum{0, 0, 0};
  for (int32_t i = 1; i < k; ++i) sum = sum + (at(vs[i]) - base);
  return base + sum * (U(1) / U(k));
}

// Plane of face f's vertex loop evaluated in arithmetic U: unnormalised normal nn and centroid c.
// Returns the vertex count (0 if the loop does not close).
// The centroid is the mean of the corners' offsets from the first corner, plus that corner
// (mean_about). A plain sum of k coordinates of size M rounds each partial sum to an ulp of
// k M, and the mean is then off by ~sqrt(k) ulps of M: with double working coordinates that is
// the talk's eps (3-9 ulps) for a big face far off the origin (fuzz seed 7, talk/float64, case
// 1587: a 287-corner cone_disk base 1.3e6 units out; merge.h merge_is_flat's plain mean of it and
// a neighbour sat 1.6 eps off their exactly coplanar corners, so every merge into it was refused
// and 200 coplanar edges were left). The offsets are at most the face's size, and their sum
// rounds to an ulp of that: the one rounding left is the final addition.
template <class U, class T>
int32_t loop_plane(const State<T>& S, int32_t f, Vec3<U>& nn, Vec3<U>& c) {
  const int32_t e0 = S.f_edge[f];
  int32_t k = 0, e = e0;
  c = mean_about<U>(S, f, k, [&](int32_t v) { return convert<U>(S.p[v]); });
  if (k > S.ecap) return 0;
  if (k == 3) {
    nn = triangle_normal(convert<U>(S.p[S.e_head[e0]]), convert<U>(S.p[S.e_head[S.e_next[e0]]]),
                         convert<U>(S.p[S.e_head[S.e_prev[e0]]]));
    return k;
  }
  nn = {0, 0, 0};
  const Vec3<U> shift = S.mutant == kNoCentroidShift ? Vec3<U>{0, 0, 0} : c;
  Vec3<U> a = convert<U>(S.p[S.e_head[S.e_prev[e0]]]) - shift;  // tail of e0, shifted
  e = e0;
  do {
    const Vec3<U> b = convert<U>(S.p[S.e_head[e]]) - shift;
    newell_step(nn, a, b);
    a = b;
    e = S.e_next[e];
  } while (e != e0);
  return k;
}

// Recomputes normal, centroid and area of face f from its vertex loop. A face of zero area gets a
// zero normal: every distance to it is 0, so the merge pass sees it as non-convex and merges it.
//
// The plane is accumulated in double even when the hull works in float: a float Newell sum on a
// sliver face (the rim of a lens, a thin slab) has a normal error of ~eps_m / sin(angle), which
// tilts the plane by more than the plane thickness and lets points that were judged inside end
// up several eps outside the final face. Rounding the double result to float leaves a normal
// error of one float ulp; the hot loops (distances over conflict lists) stay in T.
template <class T>
void compute_plane_exact(State<T>& S, int32_t f);

// Face f's normal (twice its vector area) as a sum of exactly rounded cross products over a fan
// from one corner, the corners read from xyz (3 doubles per point). The vector area of a closed
// loop does not depend on the fan's apex, so this is Newell's normal with one rounding per fan
// triangle and component, however thin the face.
template <class T>
Vec3<double> fan_normal_exact(const State<T>& S, int32_t f, const double* xyz) {
  const int32_t e0 = S.f_edge[f];
  const double* o = xyz + 3 * size_t(S.e_head[e0]);
  Vec3<double> nn{0, 0, 0};
  int32_t e = S.e_next[e0];
  do {
    double x[3];
    exact::cross_rounded(o, xyz + 3 * size_t(S.e_head[e]), xyz + 3 * size_t(S.e_head[S.e_next[e]]), x);
    nn = nn + Vec3<double>{x[0], x[1], x[2]};
    e = S.e_next[e];
  } while (S.e_next[e] != e0);
  return nn;
}

// Working in double, a face whose long double normal cannot place a point across the hull
// within eps/64: a sliver whose cross products are nearly all cancellation. The Newell sum's
// rounding is at most ~k 2^-61 R^2 per component (k corners within R of the centroid, products
// of shifted coordinates up to 4 R^2), which tilts the unit normal by that over |n|, and a point
// of the input, within its bounding-box diagonal of the centroid, is misplaced by that times the
// diagonal. (The diagonal, not the coordinates' magnitude: far off the origin every face is small
// against the coordinates, and a bound by 2 units flagged every polygon over ~50 corners.)
// (fuzz seed 7, talk/float64, case 149: a triangle of three points 4 eps off one cube edge, 563
// units long, had a long double normal so far off that an eye on the same edge, 4.9 eps below
// its exact plane, tested 3.6e9 eps above it; the fan over that "visible" face folded into the
// hull and the final check found a point 3e8 eps outside.)
template <class T>
bool plane_ill_conditioned(const State<T>& S, int32_t f, int32_t k, const Vec3<double>& c, double len) {
  double r2 = 0;
  const int32_t e0 = S.f_edge[f];
  int32_t e = e0;
  do { r2 = std::max(r2, length2(convert<double>(S.p[S.e_head[e]]) - c)); e = S.e_next[e]; } while (e != e0);
  return double(k) * r2 * S.diag * 0x1p-55 > double(S.eps) * len;
}

// Working in double (T = double), a sliver face f (plane_ill_conditioned; c its centroid, len its
// Newell normal's length, k its corners) gets its exactly rounded fan normal, scaled by its
// largest component (scale_by_max), in nn: returns that component, 0 for an exactly degenerate
// face. -1 (nn untouched) when f is no sliver or T is float.
template <class T>
double sliver_normal(const State<T>& S, int32_t f, int32_t k, const Vec3<double>& c, double len, Vec3<double>& nn) {
  if constexpr (sizeof(T) == 8) {
    static_assert(sizeof(Vec3<T>) == 3 * sizeof(double), "S.p read as packed doubles");
    if (!plane_ill_conditioned(S, f, k, c, len)) return -1;
    nn = fan_normal_exact(S, f, reinterpret_cast<const double*>(S.p));
    return scale_by_max(nn);
  } else {
    (void)S; (void)f; (void)k; (void)c; (void)len; (void)nn;
    return -1;
  }
}

template <class T>
void compute_plane(State<T>& S, int32_t f) {
  S.plane_face = -1;
  if (S.pd) { compute_plane_exact(S, f); return; }
  Vec3<double> nn, c;
  if (S.mutant == kNoCentroidShift) {  // planted: unshifted Newell in working precision
    Vec3<T> nt, ct;
    if (loop_plane<T>(S, f, nt, ct) == 0) { S.set_error("a face loop does not close (plane)"); return; }
    nn = convert<double>(nt);
    c = convert<double>(ct);
  } else {
    // Working in double, the sums are carried in long double (x86-64: a 64-bit significand):
    // in double the talk's eps is 3 ulps of the coordinates, and a Newell sum over k corners is
    // off by ~sqrt(k) ulps of the polygon's radius, which tilts a big polygon's plane by eps
    // at its rim (fuzz seed 7, talk/float64, case 1587: a 406-corner cone_disk base whose float64
    // plane had its own corners 3.98 eps below it, so a sliver on three of them tested concave
    // and the forced merge bent the disk 4.1 eps). With float working coordinates double has
    // 29 bits to spare, which is why float32 never showed it.
    using W = std::conditional_t<sizeof(T) == 8, long double, double>;
    Vec3<W> nw, cw;
    const int32_t k = loop_plane<W>(S, f, nw, cw);
    if (k == 0) { S.set_error("a face loop does not close (plane)"); return; }
    const W lw = length(nw);
    const double len = double(lw);
    if (const double m = sliver_normal(S, f, k, convert<double>(cw), len, nn); m >= 0) {
      if (m > 0) {
        const double l = length(nn);
        S.f_area[f] = T(0.5 * l * m);
        S.f_n[f] = convert<T>(nn * (1.0 / l));
      } else {
        S.f_area[f] = 0;
        S.f_n[f] = {0, 0, 0};
      }
      S.f_c[f] = convert<T>(cw);
      ++S.count.exact_planes;
      return;
    }
    S.f_area[f] = T(0.5 * len);
    S.f_n[f] = lw > 0 ? convert<T>(nw * (W(1) / lw)) : Vec3<T>{0, 0, 0};
    S.f_c[f] = convert<T>(cw);
    if constexpr (std::is_same_v<W, double>) { S.plane_face = f; S.plane_k = k; S.plane_nn = nw; }
    return;
  }
  const double len = length(nn);
  S.f_area[f] = T(0.5 * len);
  S.f_n[f] = len > 0 ? convert<T>(nn * (1.0 / len)) : Vec3<T>{0, 0, 0};
  S.f_c[f] = convert<T>(c);
}

// `exact`: the plane from the original doubles (S.pd), not from the float-rounded S.p. Under
// float32 points an ulp apart in double round to one float, so a float plane gives such a sliver
// zero area and a zero normal; the merge pass then merges it as "not representable" although the
// exact predicates call its edges convex, and those forced merges of convex faces build the
// non-planar polygons whose repairs collapsed faces to 2-gons (fuzz seed 7 case 154, 8 points).
// Triangles take the exactly rounded cross product (zero exactly when collinear), polygons the
// sum of those over a fan from one vertex; both are pre-scaled so tiny slivers do not underflow. The
// area is zero only when the double normal is exactly zero (a positive area too small for T is
// kept as T's smallest positive value), so "zero area" means an exactly degenerate face.
template <class T>
void compute_plane_exact(State<T>& S, int32_t f) {
  auto P = [&](int32_t v) { return Vec3<double>{S.pd[3 * size_t(v)], S.pd[3 * size_t(v) + 1], S.pd[3 * size_t(v) + 2]}; };
  const int32_t e0 = S.f_edge[f];
  Vec3<double> nn{0, 0, 0};
  int32_t k = 0;
  const Vec3<double> c = mean_about<double>(S, f, k, P);
  if (k > S.ecap) { S.set_error("a face loop does not close (plane)"); return; }
  if (k == 3) {
    double x[3];
    exact::cross_rounded(S.pd + 3 * size_t(S.e_head[S.e_prev[e0]]), S.pd + 3 * size_t(S.e_head[e0]),
                         S.pd + 3 * size_t(S.e_head[S.e_next[e0]]), x);
    nn = {x[0], x[1], x[2]};
  } else if (S.f_alive[f] & kExactPlanar) {
    // every vertex lies in the reference triangle's plane (a vertex a repair deleted from the
    // face still does): its normal is the face's, one exact cross product instead of k - 2. The
    // area is then the triangle's; with `exact` only its being zero matters (merge_one).
    const int32_t* t = S.f_tri + 3 * size_t(f);
    double x[3];
    exact::cross_rounded(S.pd + 3 * size_t(t[0]), S.pd + 3 * size_t(t[1]), S.pd + 3 * size_t(t[2]), x);
    nn = {x[0], x[1], x[2]};
  } else {
    // A fan of exactly rounded cross products from one vertex, not a Newell sum about the
    // centroid: subtracting a centroid several units away rounds points an ulp apart to one
    // point, so a polygon of a far vertex and an ulp-sized run got a zero normal, was merged as
    // "not representable", and the forced merges folded faces and deleted two real vertices
    // (draw_case(1000, 7893), ulp_near_collinear, exact/float64 lost a point 22 units outside).
    // For a planar convex polygon every fan triangle has the same orientation: no cancellation.
    nn = fan_normal_exact(S, f, S.pd);
  }
  const double m = scale_by_max(nn);
  double area = 0;
  if (m > 0) {
    const double len = length(nn);
    nn = nn * (1.0 / len);
    area = 0.5 * len * m;
    if (!(T(area) > T(0))) area = double(std::numeric_limits<T>::denorm_min());
  }
  S.f_area[f] = T(area);
  S.f_n[f] = m > 0 ? convert<T>(nn) : Vec3<T>{0, 0, 0};
  S.f_c[f] = convert<T>(c);
}

// The largest of d and n . at(v) over face f's corners: the offset of the plane with normal n
// through the face's highest corner (the reported planes and the oracles' supporting planes).
template <class T, class At>
double highest_corner(const State<T>& S, int32_t f, Vec3<double> n, double d, const At& at) {
  const int32_t e0 = S.f_edge[f];
  int32_t e = e0, steps = 0;
  do { d = std::max(d, dot(n, at(S.e_head[e]))); e = S.e_next[e]; } while (e != e0 && ++steps <= S.ecap);
  return d;
}

// The same plane in double precision for output: unit normal n and offset d with n . x = d.
// d is the largest n . v over the face's vertices (not n . centroid): the reported plane supports
// the face's own vertices, so after merges (whose least-squares plane has vertices up to ~eps on
// both sides) no hull vertex lies above its own face plane. The shift is at most the face's
// planarity deviation, which validate() bounds by 2 eps.
template <class T>
void output_plane(const State<T>& S, int32_t f, double out[4]) {
  Vec3<double> nn, c;
  const int32_t k = loop_plane<double>(S, f, nn, c);
  if (!S.exact) sliver_normal(S, f, k, c, length(nn), nn);
  if (S.exact) {
    // exactly planar faces: the plane of the reference triangle, its normal computed exactly
    const int32_t* t = S.f_tri + 3 * size_t(f);
    double x[3];
    exact::cross_rounded(S.pd + 3 * size_t(t[0]), S.pd + 3 * size_t(t[1]), S.pd + 3 * size_t(t[2]), x);
    Vec3<double> xn{x[0], x[1], x[2]};
    if (scale_by_max(xn) > 0) nn = xn;  // pre-scale: tiny slivers must not underflow
  }
  const double len = length(nn);
  if (len > 0) nn = nn * (1.0 / len);
  const double d = highest_corner(S, f, nn, dot(nn, c), [&](int32_t v) {
    return S.pd ? Vec3<double>{S.pd[3 * size_t(v)], S.pd[3 * size_t(v) + 1], S.pd[3 * size_t(v) + 2]}
                : convert<double>(S.p[v]);
  });
  out[0] = nn.x; out[1] = nn.y; out[2] = nn.z; out[3] = d;
}

// Unit eigenvector of the smallest eigenvalue of the symmetric 3x3 matrix a (cyclic Jacobi,
// Golub & Van Loan §8.5; converges quadratically, a few sweeps reach double precision).
inline Vec3<double> smallest_eigenvector(double a[3][3]) {
  double v[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  for (int sweep = 0; sweep < 32; ++sweep) {
    const double off = a[0][1] * a[0][1] + a[0][2] * a[0][2] + a[1][2] * a[1][2];
    const double diag = a[0][0] * a[0][0] + a[1][1] * a[1][1] + a[2][2] * a[2][2];
    if (!(off > 1e-36 * diag)) break;
    for (int p = 0; p < 2; ++p)
      for (int q = p + 1; q < 3; ++q) {
        if (a[p][q] == 0) continue;
        const double th = (a[q][q] - a[p][p]) / (2 * a[p][q]);
        const double t = (th >= 0 ? 1.0 : -1.0) / (std::fabs(th) + std::sqrt(th * th + 1));
        const double c = 1 / std::sqrt(t * t + 1), s = t * c;
        for (int k = 0; k < 3; ++k) {  // a <- J^T a J, v <- v J
          const double akp = a[k][p], akq = a[k][q];
          a[k][p] = c * akp - s * akq;
          a[k][q] = s * akp + c * akq;
        }
        for (int k = 0; k < 3; ++k) {
          const double apk = a[p][k], aqk = a[q][k];
          a[p][k] = c * apk - s * aqk;
          a[q][k] = s * apk + c * aqk;
        }
        for (int k = 0; k < 3; ++k) {
          const double vkp = v[k][p], vkq = v[k][q];
          v[k][p] = c * vkp - s * vkq;
          v[k][q] = s * vkp + c * vkq;
        }
      }
  }
  int m = 0;
  for (int k = 1; k < 3; ++k)
    if (a[k][k] < a[m][m]) m = k;
  return {v[0][m], v[1][m], v[2][m]};
}

// Unit eigenvector of the largest eigenvalue of the symmetric 3x3 matrix a (a scatter matrix's
// principal line): the smallest one of tr(a) I - a, which has the same eigenvectors with the
// eigenvalues reversed. a is overwritten.
inline Vec3<double> largest_eigenvector(double a[3][3]) {
  const double tr = a[0][0] + a[1][1] + a[2][2];
  for (int p = 0; p < 3; ++p)
    for (int q = 0; q < 3; ++q) a[p][q] = (p == q ? tr : 0.0) - a[p][q];
  return smallest_eigenvector(a);
}

// Unit right singular vector of the smallest singular value of the m x 3 matrix whose rows are
// r (one-sided Jacobi, M. R. Hestenes 1958; J. Demmel, K. Veselic, "Jacobi's method is more
// accurate than QR", SIAM J. Matrix Anal. Appl. 13(4), 1992): plane rotations of column pairs
// until the columns are orthogonal; the singular values are then the column norms and V the
// accumulated rotations. Unlike an eigenvector of r^T r it is backward stable on the rows
// themselves, so the plane it gives is the best fit of rows perturbed by a few ulps.
inline Vec3<double> smallest_right_singular_vector(std::vector<Vec3<double>> a) {
  double v[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  auto col = [](Vec3<double>& r, int k) -> double& { return k == 0 ? r.x : (k == 1 ? r.y : r.z); };
  const double tol = std::numeric_limits<double>::epsilon() * double(std::max<size_t>(a.size(), 1));
  for (int sweep = 0; sweep < 32; ++sweep) {
    bool rotated = false;
    for (int p = 0; p < 2; ++p)
      for (int q = p + 1; q < 3; ++q) {
        double al = 0, be = 0, ga = 0;
        for (Vec3<double>& r : a) {
          const double x = col(r, p), y = col(r, q);
          al += x * x; be += y * y; ga += x * y;
        }
        // orthogonal to rounding: the dot product of two columns of m rows cannot be computed
        // closer than ~m ulps, a tighter test never ends the sweeps
        if (!(std::fabs(ga) > tol * std::sqrt(al * be))) continue;
        rotated = true;
        const double ze = (be - al) / (2 * ga);
        const double t = (ze >= 0 ? 1.0 : -1.0) / (std::fabs(ze) + std::sqrt(1 + ze * ze));
        const double cs = 1 / std::sqrt(1 + t * t), sn = cs * t;
        for (Vec3<double>& r : a) {
          const double x = col(r, p), y = col(r, q);
          col(r, p) = cs * x - sn * y;
          col(r, q) = sn * x + cs * y;
        }
        for (int k = 0; k < 3; ++k) {
          const double x = v[k][p], y = v[k][q];
          v[k][p] = cs * x - sn * y;
          v[k][q] = sn * x + cs * y;
        }
      }
    if (!rotated) break;
  }
  double nrm[3] = {0, 0, 0};
  for (Vec3<double>& r : a)
    for (int k = 0; k < 3; ++k) nrm[k] += col(r, k) * col(r, k);
  int m = 0;
  for (int k = 1; k < 3; ++k)
    if (nrm[k] < nrm[m]) m = k;
  return {v[0][m], v[1][m], v[2][m]};
}

// a += r r^T
inline void add_outer(double a[3][3], Vec3<double> r) {
  const double x[3] = {r.x, r.y, r.z};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) a[i][j] += x[i] * x[j];
}

// Centroid c and scatter matrix sum (p - c)(p - c)^T of the points point(0) .. point(m - 1),
// m > 0: least-squares planes (its smallest eigenvector) and lines (its largest).
struct Scatter {
  Vec3<double> c{0, 0, 0};
  double a[3][3] = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
};
template <class Point>
Scatter scatter_of(int64_t m, Point point) {
  Scatter s;
  for (int64_t k = 0; k < m; ++k) s.c = s.c + point(k);
  s.c = s.c * (1.0 / double(m));
  for (int64_t k = 0; k < m; ++k) add_outer(s.a, point(k) - s.c);
  return s;
}

// The planarity oracle's refit (oracles/geometry.py refit_bent_faces): a polygon with a corner
// more than tol off its unit normal n through c gets its least-squares normal instead when that
// one is flatter, oriented along n. corners(fn) calls fn(p) for each corner p (three times at most).
//
// The least-squares normal is the smallest right singular vector of the centred corner matrix,
// as the oracle computes it (np.linalg.svd), by one-sided Jacobi (smallest_right_singular_vector
// below). It used to be the smallest eigenvector of the scatter matrix sum r r^T, which squares
// the matrix's condition: on a needle of width w and length L the scatter matrix's two small
// eigenvalues differ by ~w^2, below its rounding DBL_EPSILON L^2 once w < 1e-8 L, and its
// eigenvector tilts by ~DBL_EPSILON (L/w)^2. With float32 working coordinates eps is ~2^29 double
// ulps and that was invisible; in float64 eps is 3 ulps of the coordinates and a flat quad on a
// cylinder's side (1.1 long, 4e-4 wide, 0.64 eps off the two triangles' area-weighted plane)
// measured 5-8 eps bent, so builds failed with "a face vertex lies N eps off its face plane"
// (fuzz seed 7, talk/float64: 14 of its 15 failed builds).
template <class Corners>
void refit_bent(Vec3<double>& n, Vec3<double> c, double tol, Corners corners) {
  double dev = 0;
  corners([&](Vec3<double> p) { dev = std::max(dev, std::fabs(dot(n, p - c))); });
  if (!(dev > tol)) return;  // the common case: no corner gathered, nothing allocated
  std::vector<Vec3<double>> rows;
  corners([&](Vec3<double> p) { rows.push_back(p - c); });
  Vec3<double> w = smallest_right_singular_vector(rows);
  const double lw = length(w);
  if (!(lw > 0)) return;
  w = w * (1.0 / lw);
  if (dot(w, n) < 0) w = w * -1.0;
  double dw = 0;
  corners([&](Vec3<double> p) { dw = std::max(dw, std::fabs(dot(w, p - c))); });
  if (dw < dev) n = w;
}

// Flatness of a polygon by its Chebyshev (minimax) plane: the least max |distance| of its corners
// from any plane near the unit normal n, half the spread of the heights (the mid-plane's offset
// is free). Any plane is a witness of flatness, and the planarity oracle takes this one too
// (oracles/planarity.py minimax_bend) where the least-squares and Newell planes through the
// centroid put a corner past the bound: those planes minimise the squares, not the farthest
// corner, and a polygon whose corners span 3.3 eps across can have one 2.2 eps off its
// least-squares plane (fuzz, talk/float32 and float64: 4 of the 6 builds that failed the final
// check "a face vertex lies N eps off its face plane", N = 2.04-2.28, are within 1.47-1.72 eps
// of their Chebyshev plane). Lawson's iteration (weighted least squares, each weight scaled by
// its residual) in the tangent frame of n; whatever plane it reaches is a valid witness, so
// stopping early only gives a larger value. corners(fn) calls fn(p) for each corner.
template <class Corners>
double chebyshev_bend(Vec3<double> n, Vec3<double> c, Corners corners) {
  std::vector<double> u, w, h;
  Vec3<double> t1 = std::fabs(n.x) < std::fabs(n.y) ? (std::fabs(n.x) < std::fabs(n.z) ? Vec3<double>{1, 0, 0} : Vec3<double>{0, 0, 1})
                                                     : (std::fabs(n.y) < std::fabs(n.z) ? Vec3<double>{0, 1, 0} : Vec3<double>{0, 0, 1});
  t1 = cross(n, t1);
  t1 = t1 * (1.0 / length(t1));
  const Vec3<double> t2 = cross(n, t1);
  corners([&](Vec3<double> p) {
    const Vec3<double> r = p - c;
    u.push_back(dot(r, t1)); w.push_back(dot(r, t2)); h.push_back(dot(r, n));
  });
  const size_t k = h.size();
  auto bend = [&](double a, double b) {
    double lo = INFINITY, hi = -INFINITY;
    for (size_t i = 0; i < k; ++i) {
      const double z = h[i] - a * u[i] - b * w[i];
      lo = std::min(lo, z); hi = std::max(hi, z);
    }
    return 0.5 * (hi - lo) / std::sqrt(1 + a * a + b * b);  // heights along n, distances along the tilted normal
  };
  double best = bend(0, 0);
  if (k < 4) return best;
  std::vector<double> wt(k, 1.0 / double(k));
  for (int it = 0; it < 64; ++it) {
    // weighted least squares h ~ a u + b w + d: centred 2x2 normal equations
    double sw = 0, su = 0, sv = 0, sh = 0;
    for (size_t i = 0; i < k; ++i) { sw += wt[i]; su += wt[i] * u[i]; sv += wt[i] * w[i]; sh += wt[i] * h[i]; }
    if (!(sw > 0)) break;
    const double mu = su / sw, mv = sv / sw, mh = sh / sw;
    double A = 0, B = 0, C = 0, P = 0, Q = 0;
    for (size_t i = 0; i < k; ++i) {
      const double x = u[i] - mu, y = w[i] - mv, z = h[i] - mh;
      A += wt[i] * x * x; B += wt[i] * x * y; C += wt[i] * y * y; P += wt[i] * x * z; Q += wt[i] * y * z;
    }
    const double det = A * C - B * B;
    if (!(det > 0)) break;
    const double a = (P * C - Q * B) / det, b = (A * Q - B * P) / det, d = mh - a * mu - b * mv;
    best = std::min(best, bend(a, b));
    double s = 0;
    for (size_t i = 0; i < k; ++i) { wt[i] *= std::fabs(h[i] - a * u[i] - b * w[i] - d); s += wt[i]; }
    if (!(s > 0)) break;
    for (double& x : wt) x /= s;
  }
  return best;
}

// Face f's plane in double as the oracles fit it (oracles/geometry.py): the Newell plane through
// the centroid, or, for a polygon bent more than eps off it, its least-squares plane when that one
// is flatter (Newell's normal is ill-conditioned on needles). Unit normal n, centroid c; false for
// a zero-area face.
template <class T>
bool double_plane(const State<T>& S, int32_t f, Vec3<double>& n, Vec3<double>& c) {
  const int32_t k = loop_plane<double>(S, f, n, c);
  if (k == 0) return false;
  const double l = length(n);
  if (!(l > 0)) return false;
  n = n * (1.0 / l);
  if (k <= 3) return true;
  const int32_t e0 = S.f_edge[f];
  refit_bent(n, c, double(S.eps), [&](auto fn) {
    int32_t e = e0;
    do { fn(convert<double>(S.p[S.e_head[e]])); e = S.e_next[e]; } while (e != e0);
  });
  return true;
}

}  // namespace qh
