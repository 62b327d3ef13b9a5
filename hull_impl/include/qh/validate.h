// validate(): checks every invariant of the current hull; returns false and a message naming the
// first violation. Used after every iteration in trace mode and always once at the end, so a
// precision failure ends as status "failed" instead of a broken hull reported as ok.
//
// Topology: every live face's loop closes, has >= 3 edges, no repeated vertex; next/prev are
// inverse; each edge's face is the loop's face; twin(twin(e)) == e, twins lie in different faces
// and run in opposite directions; every live edge is in exactly one loop; V - E + F = 2; every
// vertex has >= 3 faces (the talk's "Topological Invariants").
// Geometry: unit normals; every face plane has the interior point strictly below it (outward);
// every edge is convex up to the plane thickness (no face centroid more than eps above a
// neighbour's plane; exactly: no neighbour vertex above the reference triangle); every face vertex
// within `planar_tol` of its own plane; every conflict point strictly outside its face.
#pragma once
#include <cmath>
#include <string>

#include "classify.h"
#include "merge.h"
#include "mesh.h"
#include "newell.h"

namespace qh {

// Reflex corners of merged polygons tolerated (in eps) by this validator. Off: measured here on
// the working Newell planes, long thin faces (box grids of aspect 1e5) read large reflex values
// from nearly collinear corners on hulls every oracle accepts, and a finite value made those
// "failed". The final check measures corners as the convexity oracle does instead, in the fitted
// plane on the unrounded input (quickhull.h reflex_free, coplanar_pass.h fitted_reflex).
constexpr double kReflexTol = 1e300;
// Planarity of merged faces (eps from their plane): at most 2 at the end (the oracles' k = 2),
// at most 4 in between (a later merge or repair may still flatten a face), in both modes.
constexpr double kPlanarFinal = 2.0, kPlanarIteration = 4.0;

struct ValidateReport {
  double max_vertex_offset = 0;  // max |distance| of a face vertex to its face plane (working units)
  double max_concavity = 0;      // max distance of a face centroid above a neighbour plane
  double max_coplanar = 0;       // max distance of a kept coplanar point above its face
  int32_t bent_face = -1;        // the face that failed the planarity bound, when one did
};

// Shape of one merged face: every vertex within `planar_tol` of its plane, no corner reflex by
// more than kReflexTol eps. Checked by validate() and, for the faces an iteration touched, by
// every iteration in plain mode too, so plain and trace builds enforce the same invariants.
template <class T>
bool face_shape_ok(State<T>& S, int32_t f, std::string& msg, double planar_k, bool chebyshev = false) {
  if (S.exact || !S.f_alive[f]) return true;
  const double eps = double(S.eps), planar_tol = planar_k * eps;
  const int32_t e0 = S.f_edge[f];
  int32_t k = 0, e = e0;
  do { ++k; e = S.e_next[e]; } while (e != e0 && k <= S.ecap);
  if (k <= 3) return true;  // a triangle's own vertices define its plane
  // measured in double against the plane the planarity oracle fits (newell.h double_plane: the
  // Newell plane, or the least-squares one when that is flatter). The float normal's rounding
  // would count as bending, and plain Newell is ill-conditioned on a polygon a sliver triangle
  // was merged into: a 1e5-point float32 sphere failed here at 2.1-2.6 eps on Newell while its
  // least-squares planes were within 2 eps.
  Vec3<double> n, cen;
  if (!double_plane(S, f, n, cen)) return true;
  double max_off = 0;
  e = e0;
  do {
    const double d = std::fabs(dot(n, convert<double>(S.p[S.e_head[e]]) - cen));
    if (d > max_off) max_off = d;
    const Vec3<double> A = convert<double>(S.p[S.tail(e)]), V = convert<double>(S.p[S.e_head[e]]),
                       B = convert<double>(S.p[S.e_head[S.e_next[e]]]);
    const double l = length(B - A);
    const double c = l > 0 ? dot(cross(V - A, B - V), n) / l : 0.0;
    if (c < -kReflexTol * eps) {
      msg = "face " + std::to_string(f) + " is not convex at vertex " + std::to_string(S.e_head[e]) + " (" + std::to_string(-c / eps) + " eps reflex)";
      return false;
    }
    e = S.e_next[e];
  } while (e != e0);
  // `chebyshev` (the final check's last word, after the cut of bent faces): a face past the bound
  // may still be flat within it by its Chebyshev plane, the planarity oracle's witness too
  // (newell.h chebyshev_bend)
  if (max_off > planar_tol && chebyshev)
    max_off = std::min(max_off, chebyshev_bend(n, cen, [&](auto fn) {
      int32_t q = e0;
      do { fn(convert<double>(S.p[S.e_head[q]])); q = S.e_next[q]; } while (q != e0);
    }));
  if (max_off > planar_tol) {
    msg = "a face vertex lies " + std::to_string(max_off / eps) + " eps off its face plane";
    return false;
  }
  return true;
}

// Do input points a and b coincide (the original doubles with `exact`, else the working ones)?
template <class T>
bool same_point(const State<T>& S, int32_t a, int32_t b) {
  if (S.pd) {
    const double *x = S.pd + 3 * size_t(a), *y = S.pd + 3 * size_t(b);
    return x[0] == y[0] && x[1] == y[1] && x[2] == y[2];
  }
  return S.p[a].x == S.p[b].x && S.p[a].y == S.p[b].y && S.p[a].z == S.p[b].z;
}

// Height of point i above face f's reported plane (output_plane), in double.
template <class T>
double output_height(const State<T>& S, int32_t f, int32_t i) {
  double o[4];
  output_plane(S, f, o);
  const Vec3<double> x = convert<double>(S.p[i]);
  return o[0] * x.x + o[1] * x.y + o[2] * x.z - o[3];
}

template <class T>
bool validate(State<T>& S, std::string& msg, ValidateReport* rep = nullptr, bool final_check = false,
              bool chebyshev = false) {
  auto fail = [&](const std::string& m) { msg = m; return false; };
  const int32_t st = ++S.stamp;
  int64_t F = 0, E = 0, V = 0, live_edges = 0;
  for (int32_t e = 0; e < S.efree.bump; ++e) live_edges += S.e_alive[e] ? 1 : 0;
  double max_off = 0, max_conc = 0, max_cop = 0;
  // 2 eps, the oracles' planarity bound (k = 2): coplanar merges keep merged faces within 1.5 eps
  // of their plane (merge.h merge_is_flat); the reported plane is pushed out to the highest
  // vertex (newell.h), so this bounds flatness, not containment
  const double planar_tol = S.exact ? 0.0 : (final_check ? kPlanarFinal : kPlanarIteration) * double(S.eps);
  for (int32_t f = 0; f < S.ffree.bump; ++f) {
    if (!S.f_alive[f]) continue;
    ++F;
    const int32_t e0 = S.f_edge[f];
    if (e0 < 0 || e0 >= S.ecap || !S.e_alive[e0]) return fail("face " + std::to_string(f) + " has a dead first edge");
    int32_t k = 0, e = e0;
    const int32_t fst = ++S.stamp;  // per-face vertex marks
    do {
      if (!S.e_alive[e]) return fail("face " + std::to_string(f) + " loop reaches a dead edge");
      if (S.e_face[e] != f) return fail("edge " + std::to_string(e) + " in the loop of face " + std::to_string(f) + " names face " + std::to_string(S.e_face[e]));
      if (S.e_prev[S.e_next[e]] != e) return fail("next/prev mismatch at edge " + std::to_string(e));
      const int32_t t = S.e_twin[e];
      if (t < 0 || t >= S.ecap || !S.e_alive[t]) return fail("edge " + std::to_string(e) + " has no live twin");
      if (S.e_twin[t] != e) return fail("twin(twin(e)) != e at edge " + std::to_string(e));
      if (S.e_face[t] == f) return fail("edge " + std::to_string(e) + " and its twin lie in the same face " + std::to_string(f));
      if (S.e_head[t] != S.tail(e)) return fail("edge " + std::to_string(e) + " and its twin do not run in opposite directions");
      const int32_t v = S.e_head[e];
      // two vertices at one point: a zero-length edge, which the oracles see as a face with a
      // repeated corner and a hole in the surface (duplicates are one vertex or none)
      if (same_point(S, v, S.tail(e))) return fail("edge " + std::to_string(e) + " has zero length (vertices " + std::to_string(S.tail(e)) + " and " + std::to_string(v) + " coincide)");
      if (S.v_mark[v] == fst) return fail("face " + std::to_string(f) + " visits vertex " + std::to_string(v) + " twice");
      S.v_mark[v] = fst;
      ++k;
      ++E;
      if (k > S.ecap) return fail("face " + std::to_string(f) + " loop does not close");
      e = S.e_next[e];
    } while (e != e0);
    if (k < 3) return fail("face " + std::to_string(f) + " has " + std::to_string(k) + " edges");
    // geometry of f
    const Vec3<T> n = S.f_n[f];
    const double nl = std::sqrt(double(dot(n, n)));
    if (!(std::fabs(nl - 1.0) < 1e-3)) return fail("face " + std::to_string(f) + " has a degenerate normal (|n| = " + std::to_string(nl) + ")");
    if (S.exact) {
      const int32_t* t = S.f_tri + 3 * size_t(f);
      if (interior_side_exact(S, t[0], t[1], t[2]) >= 0)
        return fail("face " + std::to_string(f) + " does not face outward (exact)");
      // `exact` claims eps = 0: a polygon must lie in its reference triple's plane. A concave
      // merge of faces that are not coplanar leaves one that does not (flag kExactPlanar off);
      // the final check tests its corners exactly (an 11-point float32 cone_disk with subnormal z
      // jitter, the 2026-12-15 nightly, came out ok with such a 5-gon, reflex in its plane)
      if (final_check && k > 3 && !(S.f_alive[f] & kExactPlanar)) {
        int32_t x = e0;
        do {
          const int32_t v = S.e_head[x];
          if (exact_side(S, f, v) != 0)
            return fail("face " + std::to_string(f) + " is not planar (exact): vertex " + std::to_string(v) + " is off the plane of its reference triple");
          x = S.e_next[x];
        } while (x != e0);
      }
    } else if (!(S.dist_point(f, S.interior) < T(0))) {
      return fail("face " + std::to_string(f) + " plane does not face outward");
    }
    if (!face_shape_ok(S, f, msg, final_check ? kPlanarFinal : kPlanarIteration, chebyshev)) {
      if (rep) rep->bent_face = f;
      return false;
    }
    e = e0;
    do {
      // planarity is checked for merged polygons; a triangle's own vertices define its plane
      // (their offsets only measure the normal's rounding on slivers)
      const double d = k > 3 ? std::fabs(double(S.dist(f, S.e_head[e]))) : 0.0;
      if (d > max_off) max_off = d;
      const int32_t g = S.opposite_face(e);
      if (S.exact) {
        if (exact_face_side(S, f, g) > 0)
          return fail("edge " + std::to_string(e) + " between faces " + std::to_string(f) + " and " + std::to_string(g) + " is concave (exact)");
      } else {
        const double c = double(S.dist_point(f, S.f_c[g]));
        if (c > max_conc) max_conc = c;
        if (c > double(S.eps))
          return fail("edge " + std::to_string(e) + " between faces " + std::to_string(f) + " and " + std::to_string(g) + " is concave: centroid " + std::to_string(c / double(S.eps)) + " eps above");
      }
      e = S.e_next[e];
    } while (e != e0);
    // conflict list
    // conflict and coplanar points
    const auto* r = S.seg + S.f_seg[f];
    int32_t far = -1;
    bool far_listed = false;
    for (int32_t k = 0; k < S.f_cnt[f]; ++k) {
      const int32_t i = r[k].i;
      far_listed |= i == S.f_far[f];
      T d;
      const bool out = outside(S, f, i, d);
      if (out) {
        if (far < 0 || d > S.dist(f, far)) far = i;
        // At the end a record more than eps above the working plane fails the build unless the
        // reported plane (output_plane, in double, through the highest corner) keeps it within
        // the final containment bound, 2 eps: the containment pass has judged every point by
        // that measure and let such points stay (re-inserted ones within it, coplanar-pass
        // records), and the float plane through the centroid can put one a little higher (fuzz
        // seed 1, talk/float32, a 1841-point lens: 7 re-inserted points 1.76-2.02 eps above a
        // face's float plane, within 2 eps of its reported one, ended "failed" here).
        if (final_check && !(S.safety_nets && !S.exact && output_height(S, f, i) <= 2 * double(S.eps)))
          return fail("face " + std::to_string(f) + " still has conflict point " + std::to_string(i));
      } else if (S.exact) {
        return fail("conflict point " + std::to_string(i) + " is not outside face " + std::to_string(f));
      } else {
        if (!(double(d) > -double(S.eps))) return fail("coplanar point " + std::to_string(i) + " is below the fat plane of face " + std::to_string(f));
        if (double(d) > max_cop) max_cop = double(d);
      }
    }
    // A face with a point outside must offer an eye, and its eye must be one of its points. The
    // eye need not be outside by the face's own fat plane: the final containment pass forces a
    // point back that is outside by the output or the oracle's plane (Quickhull::containment_pass,
    // State::force_conflict), and it stays the face's eye until the loop takes it (trace mode
    // failed there on builds plain mode finished ok: seed 7, talk/float32, case 6727).
    if ((far >= 0 && S.f_far[f] < 0) || (S.f_far[f] >= 0 && !far_listed))
      return fail("face " + std::to_string(f) + " farthest conflict point is stale");
  }
  if (E != live_edges) return fail("live edges outside every face loop: " + std::to_string(live_edges - E));
  if (E % 2) return fail("odd number of half-edges");
  // vertices: distinct heads of live half-edges
  const int32_t vst = ++S.stamp;
  for (int32_t e = 0; e < S.efree.bump; ++e) {
    if (!S.e_alive[e]) continue;
    const int32_t v = S.e_head[e];
    if (S.v_mark[v] != vst) { S.v_mark[v] = vst; ++V; }
  }
  // no hull vertex is a conflict or coplanar record of a face: taken as an eye again, its fan
  // would pinch the surface at the vertex it already is (mesh.h drop_other_records)
  for (int32_t f = 0; f < S.ffree.bump; ++f) {
    if (!S.f_alive[f]) continue;
    const auto* r = S.seg + S.f_seg[f];
    for (int32_t k = 0; k < S.f_cnt[f]; ++k)
      if (S.v_mark[r[k].i] == vst) return fail("hull vertex " + std::to_string(r[k].i) + " is also a point recorded on face " + std::to_string(f));
  }
  // degree >= 3: walk around each vertex once (from one incoming edge), counting faces
  const int32_t dst = ++S.stamp;
  for (int32_t e = 0; e < S.efree.bump; ++e) {
    if (!S.e_alive[e]) continue;
    const int32_t v = S.e_head[e];
    if (S.v_mark[v] == dst) continue;
    S.v_mark[v] = dst;
    int32_t deg = 0, x = e;
    do {
      ++deg;
      x = S.e_twin[S.e_next[x]];  // next incoming edge around v
      if (deg > S.ecap) return fail("edges around vertex " + std::to_string(v) + " do not close");
    } while (x != e);
    if (deg < 3) return fail("vertex " + std::to_string(v) + " has " + std::to_string(deg) + " faces");
  }
  if (V - E / 2 + F != 2)
    return fail("Euler characteristic V - E + F = " + std::to_string(V - E / 2 + F) + " (V=" + std::to_string(V) + ", E=" + std::to_string(E / 2) + ", F=" + std::to_string(F) + ")");
  (void)planar_tol;  // planarity is judged by face_shape_ok (double Newell plane)
  if (rep) { rep->max_vertex_offset = max_off; rep->max_concavity = max_conc; rep->max_coplanar = max_cop; }
  (void)st;
  return true;
}

}  // namespace qh
