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
#include "mesh.h"

namespace qh {

// Recomputes normal, centroid and area of face f from its vertex loop. A face of zero area gets a
// zero normal: every distance to it is 0, so the merge pass sees it as non-convex and merges it.
template <class T>
void compute_plane(State<T>& S, int32_t f) {
  const int32_t e0 = S.f_edge[f];
  Vec3<T> c{0, 0, 0};
  int32_t k = 0, e = e0;
  do { c = c + S.p[S.e_head[e]]; ++k; e = S.e_next[e]; } while (e != e0);
  c = c * (T(1) / T(k));
  Vec3<T> nn{0, 0, 0};
  e = e0;
  Vec3<T> a = S.p[S.e_head[S.e_prev[e0]]] - c;  // tail of e0
  do {
    Vec3<T> b = S.p[S.e_head[e]] - c;
    nn.x += (a.y - b.y) * (a.z + b.z);
    nn.y += (a.z - b.z) * (a.x + b.x);
    nn.z += (a.x - b.x) * (a.y + b.y);
    a = b;
    e = S.e_next[e];
  } while (e != e0);
  T len = length(nn);
  S.f_area[f] = T(0.5) * len;
  S.f_n[f] = len > T(0) ? nn * (T(1) / len) : Vec3<T>{0, 0, 0};
  S.f_c[f] = c;
}

// The same plane in double precision for output: unit normal n and offset d with n . x = d.
template <class T>
void output_plane(const State<T>& S, int32_t f, double out[4]) {
  const int32_t e0 = S.f_edge[f];
  Vec3<double> c{0, 0, 0};
  int32_t k = 0, e = e0;
  do { c = c + convert<double>(S.p[S.e_head[e]]); ++k; e = S.e_next[e]; } while (e != e0);
  c = c * (1.0 / k);
  Vec3<double> nn{0, 0, 0};
  Vec3<double> a = convert<double>(S.p[S.e_head[S.e_prev[e0]]]) - c;
  e = e0;
  do {
    Vec3<double> b = convert<double>(S.p[S.e_head[e]]) - c;
    nn.x += (a.y - b.y) * (a.z + b.z);
    nn.y += (a.z - b.z) * (a.x + b.x);
    nn.z += (a.x - b.x) * (a.y + b.y);
    a = b;
    e = S.e_next[e];
  } while (e != e0);
  double len = length(nn);
  if (len > 0) nn = nn * (1.0 / len);
  out[0] = nn.x; out[1] = nn.y; out[2] = nn.z; out[3] = dot(nn, c);
}

}  // namespace qh
