// Horizon: the closed loop of edges between faces visible from the eye point and faces that are not.
//
// The talk, "Quickhull 3D: Finding the Horizon": a flood fill (depth-first search over the planar
// face graph) from the eye's conflict face; cross an edge into a neighbour; if it is visible keep
// going, otherwise record the crossed edge as a horizon edge and continue with the next edge of the
// current face; faces already visited are marked and skipped. "On termination we have a list of
// all edges defining the horizon in a closed CCW loop." Recursion is replaced by an explicit stack
// (one frame per visible face, so the stack is bounded by the face pool): no stack overflow on a
// large visible cap. The loop is then checked to be one simple cycle: consecutive edges share a
// vertex and no vertex repeats. A pinched or split horizon (the talk's "A Pinched Horizon") means
// the hull was not healthy: no cone is glued over it. An eye within the thick-face bound of every
// face it sees is left out instead (quickhull.h defer_eye); otherwise the build stops with status
// failed.
#pragma once
#include <cstdio>
#include <string>

#include "classify.h"
#include "mesh.h"

namespace qh {

template <class T>
inline bool visible_from(State<T>& S, int32_t f, int32_t eye) {
  T d;
  ++S.count.plane_tests;
  if (S.mutant == kVisibleOnPlane) return S.dist(f, eye) >= T(0);
  return outside(S, f, eye, d);
}

// Fills S.vis (visible faces) and S.hz/hz_a/hz_b/hz_t (horizon edges in CCW order, their tails,
// heads and outside twins). Returns false with a message when the horizon is not one simple loop
// (then `shape` is set: pinched, split or too short -- as opposed to a broken mesh).
// A face in S.forced counts as visible whatever its plane test says.
template <class T>
bool horizon_search(State<T>& S, int32_t eye, int32_t f0, std::string& msg, bool* shape = nullptr) {
  if (shape) *shape = false;
  const int32_t st = ++S.stamp;
  S.nvis = 0;
  S.nhz = 0;
  S.f_visit[f0] = st;
  S.vis[S.nvis++] = f0;
  int32_t top = 0;
  S.stk_face[0] = f0;
  S.stk_cur[0] = S.f_edge[f0];
  S.stk_end[0] = S.f_edge[f0];
  bool first = true;  // the start face visits all its edges, beginning at its first edge
  int64_t steps = 0;
  while (top >= 0) {
    if (++steps > 4 * int64_t(S.ecap)) { msg = "horizon search does not terminate (broken face loop)"; return false; }
    const int32_t e = S.stk_cur[top];
    if (e == S.stk_end[top] && !(top == 0 && first)) { --top; continue; }
    if (top == 0) first = false;
    S.stk_cur[top] = S.e_next[e];
    const int32_t tw = S.e_twin[e];
    const int32_t g = S.e_face[tw];
    if (S.f_visit[g] == st) continue;
    bool vis = false;
    if (S.f_nvis[g] != st) {
      vis = (S.nforced > 0 && S.is_forced(g)) || visible_from(S, g, eye);
      if (!vis) S.f_nvis[g] = st;
    }
    if (vis) {
      if (S.nvis >= S.fcap) { msg = "horizon search visits more faces than exist"; return false; }
      S.f_visit[g] = st;
      S.vis[S.nvis++] = g;
      ++top;
      S.stk_face[top] = g;
      S.stk_end[top] = tw;  // entered through tw: visit its other edges, then return
      S.stk_cur[top] = S.e_next[tw];
    } else {
      S.hz[S.nhz++] = e;
      if (S.mutant == kHorizonOverflow && S.nhz > 24) {
        // planted: "reuse" a scratch slot far past the pool (long horizons: cylinder caps)
        S.hz[S.nhz + (int64_t(1) << 40)] = e;
      }
    }
  }
  // one simple closed loop?
  const int32_t n = S.nhz;
  if (shape) *shape = true;  // until the loop is found simple
  if (n < 3) {
    msg = "horizon has " + std::to_string(n) + " edges (needs >= 3)";
    return false;
  }
  for (int32_t k = 0; k < n; ++k) {
    const int32_t e = S.hz[k], en = S.hz[(k + 1) % n];
    const int32_t a = S.tail(e), b = S.e_head[e];
    if (S.tail(en) != b) {
      msg = "horizon is not a closed loop: edge " + std::to_string(k) + " ends at vertex " +
            std::to_string(b) + " but the next edge starts at " + std::to_string(S.tail(en));
      return false;
    }
    if (S.v_mark[a] == st) {
      msg = "horizon is not simple: vertex " + std::to_string(a) + " appears twice (pinched horizon)";
      return false;
    }
    S.v_mark[a] = st;
    S.hz_a[k] = a;
    S.hz_b[k] = b;
    S.hz_t[k] = S.e_twin[e];
  }
  if (shape) *shape = false;
  return true;
}

// Beyond the talk: a fan triangle (a, b, eye) must face outward. With fat planes it need not: an
// eye a little over eps above its face, beyond the edge a -> b in projection and within eps of
// the plane of the face g across that edge (so g tests "not visible"), makes a triangle folded
// back over g, its normal pointing into the hull. Its edges can pass every local convexity test
// (a centroid test sees a nearly flat pair), so the merges keep it, and the points it should
// cover are judged against an inverted plane from then on: dropped as inside when they are above
// it, assigned to it when they are inside (fuzz, seed 7, a 79k-point float32 cone 0.004 across,
// draw_large_case(11, 307): at iteration 6253 an eye 1.35 eps above a long sliver face gave two
// such triangles, and by the end 93% of the input lay up to 8e4 eps outside). A folded triangle
// means the eye sees g within the tolerance: g joins the visible set and the search runs again.
// (Qhull's qh_findhorizon marks a horizon facet with the point above -MAXcoplanar "coplanar
// horizon" and merges the new facets into it afterwards, qh_premerge -> qh_mergecycle; here the
// eye's cone covers it instead, so the fan over its far edges replaces it.) Folded: the initial
// tetrahedron's centroid, inside every face of a valid hull (thousands of eps inside on solid
// input), more than eps above the triangle's plane, decided in double from the rounded
// coordinates (a fold by rounding alone would leave it within a few eps; so would any plane of
// a hull a few eps across, where the test says nothing: a 378-point gaussian cluster, case
// 1764, had folds with the centroid 0.2 eps above and ended failed with an inverted face when
// they were widened). A few rounds at most; if one of them pinches the horizon, or folds remain
// after kMaxForce rounds, the talk's horizon is used.
constexpr int kMaxForce = 8;
// A needle fan triangle: its smallest altitude (|n| over its longest side) is within this many
// eps, so its orientation is rounding, and so is its fold test (a needle standing across the
// surface puts the centroid 1e5-1e14 eps to one side of its plane). A folded needle over a face
// the eye is more than eps below used to end the widening as any such fold does, leaving a real
// fold of the same fan in place; the merges then grew the inverted triangle into a face bent
// 3e5 eps (fuzz seed 1, a 1000-point rotated lattice, talk/float32, case 6897: needle 2.0 eps,
// real fold 0.43 eps below its neighbour) or 9e13 eps (seed 8, talk/float64, a 674-point
// polytope_edges icosahedron, case 3097: needle 2.8 eps). 4 eps: both; 8 eps ended one more
// seed-8 float64 build "failed" (case 1373, which 4 eps fixes).
constexpr double kNeedleAltitude = 4.0;
// An inverted fan triangle: one whose normal is more than 120 degrees from the normal of the
// visible face it replaces across its horizon edge (the eye lies beyond that edge, nearly in the
// face's plane, not above the face). A fold of that kind widens over a neighbour the eye is up to
// this many eps below (others: eps, as above). The eye then sits in the band where two nearly
// coplanar planes disagree, a few eps either way, and its cone over both faces is the convex
// one. Farther below, the fold is left to quickhull.h leave_inverted_eye. Of 1000 nightly large
// cases (seed 2026121505, talk/float32) 20 builds failed; leaving such eyes out past eps, 16;
// widening up to 4 eps first, 12; with kInvertedDepth, 13 (2 eps: 14, and a seed-8 lens the
// talk's horizon left clean failed).
constexpr double kInvertedWiden = 4.0;
// ... and the interior point lies more than this many eps above it: where the hull is only a
// few dozen eps thick across the triangle (lenses, prisms, thin tori), orientations are within
// rounding of the interior point, the inversion says little, and the talk's horizon was
// measured better (campaign seeds 1 and 7-9: 6 builds ended "failed" with the eye left out or
// the fold widened where the interior point was 5-97 eps above; the large cases' inversions
// had it 700-9e5 eps above).
constexpr double kInvertedDepth = 128.0;

// Adds the faces across folded fan edges to S.forced and returns how many folds there are, or
// -1 when the list is full or a fold lies over a face the eye is more than eps (kInvertedWiden eps
// for an inverted triangle, which then sets `inverted`) below (Qhull's
// coplanar-horizon bound, MAXcoplanar, is the same kind of test): that face is not visible
// within the tolerance either, and widening over it puts the eye's cone below it and
// folds the fan over its other edges in turn (seen: a float32 torus, an eye 393 eps above its
// face and 0.16 eps above the neighbour that folded, cascading into faces 1e4 eps above it).
// A needle's fold over such a face (kNeedleAltitude) is passed over instead once `solid` says a
// fold of a triangle that is no needle was seen, in this round or an earlier one of the same
// eye: the widening goes on for that fold, and the needle is left to the merges, as a sliver.
// With needle folds alone the rule is as before: passing them over always (tried first) fixed 3
// builds of the seed 7-9 talk sets and ended 4 others "failed", capsules and spheres a few eps
// thick, where every fold test is noise.
template <class T>
int32_t folded_fan_edges(State<T>& S, int32_t eye, bool& solid, bool& inverted) {
  const Vec3<double> q = convert<double>(S.p[eye]), c = convert<double>(S.interior);
  const double eps = double(S.eps);
  int32_t folded = 0;
  bool needle_below = false;
  for (int32_t k = 0; k < S.nhz; ++k) {
    const Vec3<double> a = convert<double>(S.p[S.hz_a[k]]), b = convert<double>(S.p[S.hz_b[k]]);
    Vec3<double> n = cross(b - a, q - a);
    if constexpr (sizeof(T) == 8) {
      // an eye nearly on the edge's line makes this all cancellation in double (float
      // coordinates multiply exactly in double): the exactly rounded product then, as newell.h
      // plane_ill_conditioned does for the faces
      if (length2(n) < 0x1p-32 * length2(b - a) * length2(q - a)) {
        double x[3];
        exact::cross_rounded(&S.p[S.hz_a[k]].x, &S.p[S.hz_b[k]].x, &S.p[eye].x, x);
        n = {x[0], x[1], x[2]};
      }
    }
    if (dot(n, c - a) > eps * length(n)) {
      const int32_t g = S.e_face[S.hz_t[k]];
      const double longest = std::max(length(b - a), std::max(length(q - a), length(q - b)));
      const bool needle = !(length(n) > kNeedleAltitude * eps * longest);
      const Vec3<double> fv = convert<double>(S.f_n[S.e_face[S.hz[k]]]);  // the visible face's
      const bool flip = !needle && dot(n, fv) < -0.5 * length(n) * length(fv) &&
                        dot(n, c - a) > kInvertedDepth * eps * length(n);
      if (!(S.dist(g, eye) > -S.eps * T(flip ? kInvertedWiden : 1.0))) {
        if (!needle) { inverted = flip; return -1; }
        needle_below = true;
        continue;
      }
      if (!needle) solid = true;
      if (!S.is_forced(g)) {
        if (S.nforced >= State<T>::kMaxForced) return -1;
        S.forced[S.nforced++] = g;
      }
      ++folded;
    }
  }
  if (needle_below && !solid) return -1;
  return folded;
}

// `inverted` (when given): the widening stopped at an inverted triangle over a face the eye is
// below (folded_fan_edges); the caller leaves the eye out instead of using the talk's horizon.
template <class T>
bool build_horizon(State<T>& S, int32_t eye, int32_t f0, std::string& msg, bool* shape = nullptr,
                   bool* inverted = nullptr) {
  S.nforced = 0;
  if (inverted) *inverted = false;
  bool ok = horizon_search(S, eye, f0, msg, shape);
  if (ok && S.safety_nets && !S.exact && S.mutant == 0) {
    int round = 0, folds = 0;
    bool solid = false, flip = false;
    while (round < kMaxForce && (folds = folded_fan_edges(S, eye, solid, flip)) > 0) {
      ++round;
      std::string m2;
      if (!horizon_search(S, eye, f0, m2)) { round = kMaxForce + 1; break; }
    }
    if (inverted) *inverted = folds < 0 && flip;
    if (round > 0) {
      if (round > kMaxForce || folds != 0) {
        // no clean horizon: back to the talk's
        S.nforced = 0;
        ok = horizon_search(S, eye, f0, msg, shape);
      } else {
        ++S.count.horizons_widened;
      }
    }
  }
  if (!ok) return false;
  S.count.horizon_edges += S.nhz;
  if (S.nhz > S.count.max_horizon) S.count.max_horizon = S.nhz;
  return true;
}

}  // namespace qh
