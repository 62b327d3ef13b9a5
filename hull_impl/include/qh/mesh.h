// Half-edge mesh and all per-build state, as flat parallel arrays with int32 indices.
//
// Layout follows the talk's "Implementation: Half-Edge Mesh" slides, but index-based: a half-edge
// stores its head vertex (as J. Lloyd's QuickHull3D does; the tail is head(prev)), its twin, the
// next/prev edges of its face loop and its face. A face stores its first edge, its plane (unit
// normal and centroid; the plane passes through the centroid), its area and the head of its
// conflict list. Vertices are input indices; conflict lists are singly linked through cn[i].next.
// Everything lives in one Arena sized from N before the first iteration; the iteration loop never
// allocates.
#pragma once
#include <cstdint>
#include <limits>

#include "pool.h"
#include "vec3.h"

namespace qh {

struct Counters {
  int64_t iterations = 0, merges = 0, repairs_triangle = 0, repairs_edge = 0, horizon_edges = 0,
          max_horizon = 0, orphans = 0, plane_tests = 0, exact_tests = 0;
};

template <class T>
struct State {
  // ---- input, rescaled by a power of two and rounded to T
  int32_t n = 0;
  Vec3<T>* p = nullptr;
  const double* pd = nullptr;  // the same coordinates in double (for exact predicates), or null
  T eps = 0;
  bool exact = false;
  bool merge_larger = true;   // first merge pass judges convexity against the larger face
  bool keep_plane = false;    // on merge keep the better of the two planes instead of rebuilding
  Vec3<T> interior{0, 0, 0};  // centroid of the initial tetrahedron: strictly inside every face
  double interior_d[3] = {0, 0, 0};

  // ---- half-edges
  int32_t ecap = 0;
  int32_t *e_head = nullptr, *e_twin = nullptr, *e_next = nullptr, *e_prev = nullptr, *e_face = nullptr;
  uint8_t* e_alive = nullptr;
  FreeList efree;

  // ---- faces
  int32_t fcap = 0;
  int32_t *f_edge = nullptr, *f_conf = nullptr, *f_cop = nullptr, *f_far = nullptr;
  int32_t *f_visit = nullptr, *f_nvis = nullptr, *f_work = nullptr, *f_tri = nullptr;  // f_tri: 3 per face
  Vec3<T>*f_n = nullptr, *f_c = nullptr;
  T *f_area = nullptr, *f_fardist = nullptr;
  uint8_t *f_alive = nullptr, *f_active = nullptr;
  FreeList ffree;

  // ---- per input point
  // Conflict / coplanar / orphan list node: a copy of the point next to its link, so walking a
  // list touches one cache line per point instead of three arrays (the lists visit points in
  // input order, i.e. randomly in memory; this was the build's main cost on 1e6 points).
  struct Node {
    Vec3<T> q;
    int32_t next;
  };
  Node* cn = nullptr;
  int32_t* v_mark = nullptr;  // stamps (horizon simplicity, validate)
  uint8_t* v_readded = nullptr;  // deleted by a repair and repartitioned once already

  // ---- scratch (all bounded by ecap or fcap)
  int32_t *active = nullptr, nactive = 0;  // faces whose conflict list is non-empty
  int32_t *stk_face = nullptr, *stk_end = nullptr, *stk_cur = nullptr;
  int32_t *vis = nullptr, nvis = 0;
  int32_t *hz = nullptr, *hz_a = nullptr, *hz_b = nullptr, *hz_t = nullptr, nhz = 0;
  int32_t *work = nullptr, nwork = 0;
  int32_t *shared = nullptr;
  int32_t orphans = -1;
  int32_t stamp = 0, wstamp = 0;

  Counters count;
  bool exhausted = false;
  // First broken-topology condition met inside an operation (a loop that does not close, a face
  // killed twice...). Every loop over a face or list is bounded; on overflow it sets this and
  // returns, and the iteration ends the build with status failed instead of hanging or crashing.
  const char* error = nullptr;
  void set_error(const char* m) { if (!error) error = m; }

  // Carves every array out of `a`; called once measuring and once for real.
  void carve(Arena& a) {
    e_head = a.take<int32_t>(ecap); e_twin = a.take<int32_t>(ecap); e_next = a.take<int32_t>(ecap);
    e_prev = a.take<int32_t>(ecap); e_face = a.take<int32_t>(ecap); e_alive = a.take<uint8_t>(ecap);
    efree.stack = a.take<int32_t>(ecap); efree.cap = ecap;
    f_edge = a.take<int32_t>(fcap); f_conf = a.take<int32_t>(fcap); f_cop = a.take<int32_t>(fcap); f_far = a.take<int32_t>(fcap);
    f_visit = a.take<int32_t>(fcap); f_nvis = a.take<int32_t>(fcap); f_work = a.take<int32_t>(fcap);
    f_tri = a.take<int32_t>(3 * size_t(fcap));
    f_n = a.take<Vec3<T>>(fcap); f_c = a.take<Vec3<T>>(fcap);
    f_area = a.take<T>(fcap); f_fardist = a.take<T>(fcap);
    f_alive = a.take<uint8_t>(fcap); f_active = a.take<uint8_t>(fcap);
    ffree.stack = a.take<int32_t>(fcap); ffree.cap = fcap;
    cn = a.take<Node>(n); v_mark = a.take<int32_t>(n); v_readded = a.take<uint8_t>(n);
    active = a.take<int32_t>(fcap);
    stk_face = a.take<int32_t>(fcap); stk_end = a.take<int32_t>(fcap); stk_cur = a.take<int32_t>(fcap);
    vis = a.take<int32_t>(fcap);
    hz = a.take<int32_t>(ecap); hz_a = a.take<int32_t>(ecap); hz_b = a.take<int32_t>(ecap); hz_t = a.take<int32_t>(ecap);
    work = a.take<int32_t>(fcap);
    shared = a.take<int32_t>(ecap);
  }

  // ---- topology helpers
  int32_t tail(int32_t e) const { return e_head[e_prev[e]]; }
  int32_t opposite_face(int32_t e) const { return e_face[e_twin[e]]; }
  int32_t face_size(int32_t f) {
    int32_t k = 0, e = f_edge[f];
    do { ++k; e = e_next[e]; } while (e != f_edge[f] && k <= ecap);
    if (k > ecap) set_error("a face loop does not close");
    return k;
  }

  int32_t new_edge() {
    int32_t e = efree.alloc();
    if (e < 0) { exhausted = true; return -1; }
    e_alive[e] = 1;
    return e;
  }
  void free_edge(int32_t e) { e_alive[e] = 0; efree.release(e); }

  int32_t new_face() {
    bool fresh = ffree.top == 0;
    int32_t f = ffree.alloc();
    if (f < 0) { exhausted = true; return -1; }
    if (fresh) f_active[f] = 0;  // f_active <=> f is in `active` exactly once; survives reuse
    f_alive[f] = 1; f_conf[f] = -1; f_cop[f] = -1; f_far[f] = -1; f_fardist[f] = T(0);
    f_visit[f] = -1; f_nvis[f] = -1; f_work[f] = -1;
    return f;
  }

  // ---- conflict lists
  // Signed distance of point i above face f, measured from the face centroid: n . (p - c).
  T dist(int32_t f, int32_t i) const { return dot(f_n[f], p[i] - f_c[f]); }
  T dist_point(int32_t f, Vec3<T> q) const { return dot(f_n[f], q - f_c[f]); }

  void add_conflict(int32_t f, int32_t i, T d) {
    cn[i].next = f_conf[f];
    f_conf[f] = i;
    if (f_far[f] < 0 || d > f_fardist[f]) { f_far[f] = i; f_fardist[f] = d; }
    if (!f_active[f]) { f_active[f] = 1; active[nactive++] = f; }
  }
  void push_orphan(int32_t i) { cn[i].next = orphans; orphans = i; ++count.orphans; }
  // Coplanar list (as Qhull's coplanar sets): points within the fat plane of their best face,
  // -eps < d <= eps. They are not dropped, because the new faces of a later iteration can lie up
  // to ~eps lower than the faces they replace; repartitioning them with the orphans keeps every
  // input point within the plane thickness of the final hull instead of letting the error grow by
  // ~eps per iteration.
  void add_coplanar(int32_t f, int32_t i, T d) {
    cn[i].next = f_cop[f];
    f_cop[f] = i;
    (void)d;
  }
  // Moves the whole conflict list of f to the orphan list (skipping `except`).
  void dump_conflicts(int32_t f, int32_t except = -1) {
    int32_t i = f_conf[f], guard = 0;
    while (i >= 0) {
      if (++guard > n) { set_error("a conflict list does not end"); break; }
      int32_t nx = cn[i].next;
      if (i != except) push_orphan(i);
      i = nx;
    }
    f_conf[f] = -1; f_far[f] = -1; f_fardist[f] = T(0);
    i = f_cop[f];
    guard = 0;
    while (i >= 0) {
      if (++guard > n) { set_error("a coplanar list does not end"); break; }
      int32_t nx = cn[i].next;
      if (i != except) push_orphan(i);
      i = nx;
    }
    f_cop[f] = -1;
  }
  // Kills face f (its conflicts become orphans). Its edges are freed by the caller.
  void kill_face(int32_t f) {
    if (!f_alive[f]) { set_error("a face was deleted twice"); return; }
    dump_conflicts(f);
    f_alive[f] = 0;
    ffree.release(f);
  }
  void add_work(int32_t f) {
    if (f_work[f] == wstamp) return;
    f_work[f] = wstamp;
    work[nwork++] = f;
  }
};

}  // namespace qh
