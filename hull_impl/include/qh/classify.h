// Point-versus-face classification with fat planes, or exactly for the `exact` strategy.
//
// The talk, "Quickhull 2D: Fat Planes": s = n . v - d; s > eps in front, s < -eps behind, else on
// the plane. A point is visible from (conflicts with) a face only when it is in front of it.
// With `exact`, eps = 0 and the side is the exact sign of orient3d on the face's reference
// triangle (three input points that lie exactly in the face's plane, kept through exact merges).
#pragma once
#include "mesh.h"
#include "predicates.h"

namespace qh {

template <class T>
inline int exact_side(State<T>& S, int32_t f, int32_t i) {
  ++S.count.exact_tests;
  const int32_t* t = S.f_tri + 3 * size_t(f);
  return exact::orient3d(S.pd + 3 * size_t(t[0]), S.pd + 3 * size_t(t[1]), S.pd + 3 * size_t(t[2]),
                         S.pd + 3 * size_t(i));
}

// True when point i is strictly outside the (fat) plane of face f; d receives the distance.
template <class T>
inline bool outside(State<T>& S, int32_t f, int32_t i, T& d) {
  d = S.dist(f, i);
  if (!S.exact) return d > S.eps;
  return exact_side(S, f, i) > 0;
}

// Adds point i to the conflict list of the face in faces[0..nf) it is farthest above, if it is
// outside (the talk: "assign each point to its closest face"; "We can also remove internal
// points"). A point within the fat plane of its best face (-eps < d <= eps) goes to that face's
// coplanar list; anything deeper is inside the hull and dropped.
template <class T>
inline void partition_point(State<T>& S, const int32_t* faces, int32_t nf, int32_t i) {
  S.count.plane_tests += nf;
  int32_t best = -1;
  T bd = T(0);
  if (S.exact) {
    for (int32_t k = 0; k < nf; ++k) {
      const int32_t f = faces[k];
      if (!S.f_alive[f]) continue;
      const T d = S.dist(f, i);
      if ((best < 0 || d > bd) && exact_side(S, f, i) > 0) { best = f; bd = d; }
    }
    if (best >= 0) S.add_conflict(best, i, bd);
    return;
  }
  const Vec3<T> q = S.cn[i].q;
  for (int32_t k = 0; k < nf; ++k) {
    const int32_t f = faces[k];
    if (!S.f_alive[f]) continue;
    const T d = S.dist_point(f, q);
    if (best < 0 || d > bd) { best = f; bd = d; }
  }
  if (best < 0) return;
  if (bd > S.eps) S.add_conflict(best, i, bd);
  else if (bd > -S.eps) S.add_coplanar(best, i, bd);
}

}  // namespace qh
