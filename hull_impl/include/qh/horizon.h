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
// the hull was not healthy; the build stops with status failed instead of gluing a bad cone.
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
// heads and outside twins). Returns false with a message when the horizon is not one simple loop.
template <class T>
bool build_horizon(State<T>& S, int32_t eye, int32_t f0, std::string& msg) {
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
      vis = visible_from(S, g, eye);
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
  S.count.horizon_edges += n;
  if (n > S.count.max_horizon) S.count.max_horizon = n;
  return true;
}

}  // namespace qh
