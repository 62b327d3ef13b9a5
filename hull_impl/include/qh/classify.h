// Point-versus-face classification with fat planes, or exactly for the `exact` strategy.
//
// The talk, "Quickhull 2D: Fat Planes": s = n . v - d; s > eps in front, s < -eps behind, else on
// the plane. A point is visible from (conflicts with) a face only when it is in front of it.
// With `exact`, eps = 0 and the side is the exact sign of orient3d on the face's reference
// triangle (three input points that lie exactly in the face's plane, kept through exact merges).
#pragma once
#include <algorithm>
#include <limits>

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

// `exact`: the side of the hull's interior relative to the plane through input points a, b, c:
// -1 below, +1 above, 0 undecided (the plane cuts the initial tetrahedron). The centroid of the
// initial tetrahedron, rounded to double, is a strictly interior point only if it is strictly
// inside that tetrahedron: on a sliver tetrahedron thinner than an ulp of its coordinates (two
// of its vertices an ulp apart, fuzz: coincident_pairs, 6 points) no double point is, and the
// rounded centroid lay on a face's plane ("face does not face outward"). The tetrahedron's four
// vertices decide instead: the hull contains them, they span 3D, so below a valid face plane
// all four are on or below it and one is strictly below; if all are on or above with one above,
// the plane is inverted. orient3d is affine in its fourth point, so this is the exact side of
// every interior point of the tetrahedron whenever the four signs agree.
template <class T>
inline int interior_side_exact(const State<T>& S, int32_t a, int32_t b, int32_t c) {
  const double *A = S.pd + 3 * size_t(a), *B = S.pd + 3 * size_t(b), *C = S.pd + 3 * size_t(c);
  if (S.interior_strict) return exact::orient3d(A, B, C, S.interior_d);
  int lo = 1, hi = -1;
  for (int k = 0; k < 4; ++k) {
    const int s = exact::orient3d(A, B, C, S.pd + 3 * size_t(S.tet[k]));
    lo = std::min(lo, s);
    hi = std::max(hi, s);
  }
  if (hi <= 0 && lo < 0) return -1;
  if (lo >= 0 && hi > 0) return 1;
  return 0;
}

// True when point i is strictly outside the (fat) plane of face f; d receives the distance.
template <class T>
inline bool outside(State<T>& S, int32_t f, int32_t i, T& d) {
  d = S.dist(f, i);
  if (!S.exact) return d > S.eps;
  return exact_side(S, f, i) > 0;
}

// Repartitions the orphans [0, S.norph) over the faces faces[0..nf): each goes to the face
// it is farthest above, if it is outside (the talk: "assign each point to its closest face";
// "We can also remove internal points"); a point within the fat plane of its best face
// (-eps < d <= eps) is kept as that face's coplanar point; anything deeper is inside and dropped.
// Three streaming passes: classify, size the new segments, scatter.
// faces[0..nprimary) are tried first; the rest only for a point that is outside none of them.
template <class T>
inline void resolve_orphans(State<T>& S, const int32_t* faces, int32_t nf, int32_t nprimary = -1) {
  if (nprimary < 0 || nprimary > nf) nprimary = nf;
  using Rec = typename State<T>::Rec;
  const int32_t no = S.norph;
  S.count.plane_tests += int64_t(no) * nprimary;
  for (int32_t w = 0; w < nf; ++w) S.w_cnt[w] = 0;
  const bool first_fit = S.mutant == kFirstVisibleFace;  // hoisted: free when off
  if (S.exact || first_fit) {
    for (int32_t k = 0; k < no; ++k) {
      const Vec3<T> q = S.orphan_q(k);
      int32_t best = -1;
      T bd = T(0);
      if (S.exact) {
        const int32_t i = S.o_i[k];
        for (int32_t w = 0; w < nf; ++w) {
          const int32_t f = faces[w];
          if (!S.f_alive[f]) continue;
          const T d = S.dist_point(f, q);
          if ((best < 0 || d > bd) && exact_side(S, f, i) > 0) { best = w; bd = d; }
        }
      } else {
        for (int32_t w = 0; w < nprimary; ++w) {
          const int32_t f = faces[w];
          if (!S.f_alive[f]) continue;
          const T d = S.dist_point(f, q);
          if (best < 0 || d > bd) { best = w; bd = d; }
          if (d > S.eps) break;  // planted: the first face the point is outside of
        }
        if (!(best >= 0 && bd > S.eps)) {
          for (int32_t w = nprimary; w < nf; ++w) {
            const int32_t f = faces[w];
            if (!S.f_alive[f]) continue;
            ++S.count.plane_tests;
            const T d = S.dist_point(f, q);
            if (best < 0 || d > bd) { best = w; bd = d; }
          }
        }
        if (best >= 0 && !(bd > -S.eps)) best = -1;  // inside: dropped
      }
      S.o_face[k] = best;
      S.o_dist[k] = bd;
      if (best >= 0) ++S.w_cnt[best];
    }
  } else {
    // Faces in the outer loop and orphans (one coordinate array each) in the inner one: the
    // inner loop is the same distance n . (q - c) for every orphan, branch-free, vectorised.
    // Ties keep the first face, as a scan per orphan would.
    const T* __restrict ox = S.o_x;
    const T* __restrict oy = S.o_y;
    const T* __restrict oz = S.o_z;
    T* __restrict bd = S.o_dist;
    int32_t* __restrict bf = S.o_face;
    for (int32_t k = 0; k < no; ++k) {
      bd[k] = -std::numeric_limits<T>::infinity();
      bf[k] = -1;
    }
    for (int32_t w = 0; w < nprimary; ++w) {
      const int32_t f = faces[w];
      if (!S.f_alive[f]) continue;
      const T nx = S.f_n[f].x, ny = S.f_n[f].y, nz = S.f_n[f].z;
      const T cx = S.f_c[f].x, cy = S.f_c[f].y, cz = S.f_c[f].z;
      for (int32_t k = 0; k < no; ++k) {
        const T d = nx * (ox[k] - cx) + ny * (oy[k] - cy) + nz * (oz[k] - cz);
        const T cur = bd[k];
        const int32_t cb = bf[k];
        const int32_t m = -int32_t(d > cur);  // all ones where d wins (a mask: vectorises)
        bd[k] = d > cur ? d : cur;
        bf[k] = (cb & ~m) | (w & m);
      }
    }
    for (int32_t k = 0; k < no; ++k) {
      if (!(bf[k] >= 0 && bd[k] > S.eps)) {
        const Vec3<T> q = S.orphan_q(k);
        for (int32_t w = nprimary; w < nf; ++w) {
          const int32_t f = faces[w];
          if (!S.f_alive[f]) continue;
          ++S.count.plane_tests;
          const T d = S.dist_point(f, q);
          if (bf[k] < 0 || d > bd[k]) { bf[k] = w; bd[k] = d; }
        }
      }
      if (bf[k] >= 0 && !(bd[k] > -S.eps)) bf[k] = -1;  // inside: dropped
      if (bf[k] >= 0) ++S.w_cnt[bf[k]];
    }
  }
  // new segments: old records first, then room for the new ones
  int64_t need = 0;
  for (int32_t w = 0; w < nf; ++w)
    if (S.w_cnt[w] > 0) need += S.w_cnt[w] + S.f_cnt[faces[w]];
  if (S.segbump + need > S.seglimit) S.compact_segments();
  if (S.segbump + need > S.segcap) { S.set_error("conflict buffer full"); return; }
  for (int32_t w = 0; w < nf; ++w) {
    if (S.w_cnt[w] == 0) continue;
    const int32_t f = faces[w];
    Rec* dst = S.seg + S.segbump;
    const Rec* src = S.seg + S.f_seg[f];
    for (int32_t k = 0; k < S.f_cnt[f]; ++k) dst[k] = src[k];
    S.f_seg[f] = int32_t(S.segbump);
    S.segbump += S.f_cnt[f] + S.w_cnt[w];
  }
  for (int32_t k = 0; k < no; ++k) {
    const int32_t w = S.o_face[k];
    if (w < 0) continue;
    const int32_t f = faces[w];
    Rec& r = S.seg[S.f_seg[f] + S.f_cnt[f]++];
    r.q = S.orphan_q(k);
    r.i = S.o_i[k];
    const T d = S.o_dist[k];
    if (S.exact || d > S.eps) {
      if (S.f_far[f] < 0 || d > S.f_fardist[f]) { S.f_far[f] = S.o_i[k]; S.f_fardist[f] = d; S.w_cnt[w] = -1; }
    }
  }
  // a face whose farthest point changed gets a fresh heap entry (older ones become stale)
  for (int32_t w = 0; w < nf; ++w) {
    if (S.w_cnt[w] != -1) continue;
    const int32_t f = faces[w];
    ++S.f_ver[f];
    S.heap_push(f);
  }
  S.norph = 0;
}

}  // namespace qh
