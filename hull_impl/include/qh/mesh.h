// Half-edge mesh and all per-build state, as flat parallel arrays with int32 indices.
//
// Layout follows the talk's "Implementation: Half-Edge Mesh" slides, but index-based: a half-edge
// stores its head vertex (as J. Lloyd's QuickHull3D does; the tail is head(prev)), its twin, the
// next/prev edges of its face loop and its face. A face stores its first edge, its plane (unit
// normal and centroid; the plane passes through the centroid), its area and the head of its
// conflict segment (see below). Vertices are input indices.
// Everything lives in one Arena sized from N before the first iteration; the iteration loop never
// allocates.
#pragma once
#include <algorithm>
#include <cstdint>
#include <limits>
#include <utility>
#include <vector>

#include "mutants.h"
#include "pool.h"
#include "vec3.h"

namespace qh {

constexpr uint8_t kExactPlanar = 2;  // State::f_alive flag bit

struct Counters {
  int64_t iterations = 0, merges = 0, repairs_triangle = 0, repairs_edge = 0, horizon_edges = 0,
          max_horizon = 0, orphans = 0, plane_tests = 0, exact_tests = 0,
          prefiltered = 0,     // points the Akl-Toussaint throw-away kept out of the conflict lists
          merges_refused = 0,  // coplanar merges undone because their repairs reached a dead end (merge.h)
          coplanar_merges = 0,  // merges the coplanar pass kept (coplanar_pass.h)
          folds_removed = 0,    // folded vertices collapsed away (vertex_removal.h)
          coplanar_groups = 0,  // of those, merges of three faces in one trial (coplanar_pass.h run_groups)
          coplanar_splits = 0,  // polygon splits the coplanar pass kept (coplanar_pass.h run_splits)
          horizons_widened = 0,  // horizons widened over faces a folded fan triangle covered (horizon.h)
          eyes_deferred = 0,     // eyes left out for a horizon that is no simple loop (quickhull.h defer_eye)
          eyes_inverted = 0,     // eyes left out for an inverted cone (quickhull.h leave_inverted_eye)
          pockets_merged = 0,    // concave merges that took the pockets they enclose along (merge.h merge_with_pockets)
          exact_planes = 0,      // float64 sliver planes taken from exact cross products (newell.h)
          reflex_cuts = 0,       // faces the final check cut for a reflex corner (quickhull.h reflex_free)
          // the final containment check (quickhull.h containment_pass), summed over its passes:
          contain_tested = 0,      // points judged against the planes (every plane, or a walk's)
          contain_walked = 0,      // of those, points beyond the walk's inner ball (walk.h)
          contain_reinserted = 0,  // points put back into the loop
          contain_partial = 0;     // passes that did not judge every point (a sample, or none)
};

// A visible face holding more records than this has its coplanar points dropped when it is
// deleted, not re-tested (State::dump_visible: a work bound).
constexpr int32_t kKeepCoplanar = 256;

template <class T>
struct State {
  // ---- input, rescaled by a power of two and rounded to T
  int32_t n = 0;
  Vec3<T>* p = nullptr;
  const double* pd = nullptr;  // the same coordinates in double (for exact predicates), or null
  T eps = 0;
  double diag = 0;  // the rescaled input's bounding-box diagonal (newell.h plane_ill_conditioned)
  // The double Newell normal (unnormalised) of the face compute_plane saw last, when it computed
  // one in double (float32 working precision): merge.h merge_one reads it for the merged face's
  // reflex test instead of summing the same loop again (and its corner count, plane_k).
  // plane_face = -1: none.
  int32_t plane_face = -1, plane_k = 0;
  Vec3<double> plane_nn{0, 0, 0};
  bool exact = false;
  int mutant = 0;  // planted bug (mutants.h), 0 = none
  bool safety_nets = true;  // Options::safety_nets
  bool merge_larger = true;   // first merge pass judges convexity against the larger face
  bool keep_plane = false;    // on merge keep the better of the two planes instead of rebuilding
  Vec3<T> interior{0, 0, 0};  // centroid of the initial tetrahedron: strictly inside every face
  double interior_d[3] = {0, 0, 0};
  // exact: the initial tetrahedron's vertices, and whether interior_d is strictly inside it (see
  // classify.h interior_side_exact: on a tetrahedron thinner than an ulp no double point is)
  int32_t tet[4] = {-1, -1, -1, -1};
  bool interior_strict = false;

  // ---- half-edges
  int32_t ecap = 0;
  int32_t *e_head = nullptr, *e_twin = nullptr, *e_next = nullptr, *e_prev = nullptr, *e_face = nullptr;
  uint8_t* e_alive = nullptr;
  FreeList efree;

  // ---- faces
  int32_t fcap = 0;
  int32_t *f_edge = nullptr, *f_far = nullptr;
  int32_t *f_visit = nullptr, *f_nvis = nullptr, *f_work = nullptr, *f_tri = nullptr;  // f_tri: 3 per face
  Vec3<T>*f_n = nullptr, *f_c = nullptr;
  T *f_area = nullptr, *f_fardist = nullptr;
  // f_alive: nonzero for a live face; with `exact`, bit kExactPlanar also says every vertex lies
  // exactly in the face's reference plane (merge.h exact_edge_side). A bit of this byte, not an
  // array of its own, so every journal and undo log that restores f_alive restores it too.
  uint8_t* f_alive = nullptr;
  FreeList ffree;

  // ---- conflict lists: contiguous segments of point records
  // Each face owns one segment [f_seg, f_seg + f_cnt) of `seg`: its conflict points (d > eps,
  // the farthest one in f_far) and its coplanar points (-eps < d <= eps). A record carries the
  // point's coordinates, so repartitioning streams through memory instead of chasing indices
  // over a million random points (that chase was 2/3 of the build time). Segments are bump
  // allocated; when the buffer is full the live segments are compacted into the other buffer.
  // Live records <= N, so two buffers of 2N records never overflow.
  struct Rec {
    Vec3<T> q;
    int32_t i;
  };
  Rec* segbuf[2] = {nullptr, nullptr};
  Rec* seg = nullptr;
  int64_t segcap = 0, segbump = 0;
  // Compaction is due once the bump pointer passes seglimit (2x the live records after the last
  // compaction, at least 64k), long before segcap: the two buffers are then reused instead of
  // the bump walking through fresh pages (each first touch is a page fault, a tenth of a large
  // build). Live records shrink as the hull grows, so compactions get cheaper.
  int64_t seglimit = 0;
  int32_t *f_seg = nullptr, *f_cnt = nullptr;
  // orphans of the current iteration (coordinates and index, one array each: the repartition
  // runs face by face over them, vectorised), and their assignment scratch
  T *o_x = nullptr, *o_y = nullptr, *o_z = nullptr;
  int32_t* o_i = nullptr;
  int32_t norph = 0, orphcap = 0;
  int32_t* o_face = nullptr;
  T* o_dist = nullptr;
  int32_t* w_cnt = nullptr;  // per work-list entry: records assigned this iteration

  // ---- per input point
  int32_t* v_mark = nullptr;  // stamps (horizon simplicity, validate)
  // 1: deleted by a repair and repartitioned once already; kReinserted: put back by the final
  // containment pass (merge.h connect_edges: a tentative merge may not delete it again)
  uint8_t* v_readded = nullptr;
  static constexpr uint8_t kReinserted = 2;

  // ---- scratch (all bounded by ecap or fcap)
  // Eye selection: a binary max-heap of (farthest distance, face, version) with lazy deletion.
  // Every change of a face's farthest point bumps f_ver, so older entries are skipped when popped.
  // (A linear scan over faces with conflicts is O(F) per iteration: O(N^2) on a sphere.)
  struct HeapEntry {
    T d;
    int32_t f, ver;
  };
  HeapEntry* heap = nullptr;
  int32_t nheap = 0, heapcap = 0;
  int32_t* f_ver = nullptr;
  int32_t *stk_face = nullptr, *stk_end = nullptr, *stk_cur = nullptr;
  int32_t *vis = nullptr, nvis = 0;
  int32_t *hz = nullptr, *hz_a = nullptr, *hz_b = nullptr, *hz_t = nullptr, nhz = 0;
  int32_t *work = nullptr, nwork = 0;
  // faces the horizon search treats as visible whatever their plane test (horizon.h
  // build_horizon: a folded fan triangle covered them); a few at most, so a short list
  static constexpr int32_t kMaxForced = 64;
  int32_t forced[kMaxForced];
  int32_t nforced = 0;
  bool is_forced(int32_t f) const {
    for (int32_t k = 0; k < nforced; ++k)
      if (forced[k] == f) return true;
    return false;
  }
  int32_t *shared = nullptr;
  int32_t stamp = 0, wstamp = 0;

  // ---- undo log of one tentative merge (merge.h: journal_*). Each record is an edge's or a
  // face's topology/plane before a write, restored in reverse order. Fixed capacity: a merge
  // whose log overflows cannot be undone and keeps the old behaviour (its error stands).
  static constexpr int32_t kJournalEdges = 1024, kJournalFaces = 256, kJournalVerts = 128;  // ~40 kB
  struct JEdge {
    int32_t e, twin, next, prev, face, head;
    uint8_t alive;
  };
  struct JFace {
    int32_t f, edge, tri[3];
    Vec3<T> n, c;
    T area;
    uint8_t alive;
  };
  JEdge* j_edge = nullptr;
  JFace* j_face = nullptr;
  int32_t* j_vert = nullptr;  // orphan slots of the vertices the merge's repairs deleted
  int32_t nj_edge = 0, nj_face = 0, nj_vert = 0, j_etop = 0, j_ftop = 0;
  bool j_on = false, j_overflow = false;
  Counters j_count;

  // ---- undo log of one trial of the coplanar pass (coplanar_pass.h TrialUndo). While tlog is
  // set, the journal hooks (merge.h journal_*) also append here, without a capacity limit: the
  // pass runs after the main loop, where growing a vector is no per-iteration allocation. A face
  // record also keeps the face's conflict segment (the coplanar points it holds after the loop),
  // which dump_conflicts and resolve_orphans rewrite.
  struct TFace {
    int32_t f, edge, tri[3], seg, cnt, far;
    Vec3<T> n, c;
    T area, fardist;
    uint8_t alive;
  };
  struct TrialLog {
    std::vector<JEdge> edges;
    std::vector<TFace> faces;
    std::vector<std::pair<int32_t, uint8_t>> verts;  // vertex, its v_readded before the trial
  };
  TrialLog* tlog = nullptr;
  void tlog_face(int32_t f) {
    const int32_t* t = f_tri + 3 * size_t(f);
    tlog->faces.push_back({f, f_edge[f], {t[0], t[1], t[2]}, f_seg[f], f_cnt[f], f_far[f], f_n[f], f_c[f], f_area[f], f_fardist[f], f_alive[f]});
  }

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
    f_edge = a.take<int32_t>(fcap); f_seg = a.take<int32_t>(fcap); f_cnt = a.take<int32_t>(fcap); f_far = a.take<int32_t>(fcap);
    f_visit = a.take<int32_t>(fcap); f_nvis = a.take<int32_t>(fcap); f_work = a.take<int32_t>(fcap);
    f_tri = a.take<int32_t>(3 * size_t(fcap));
    f_n = a.take<Vec3<T>>(fcap); f_c = a.take<Vec3<T>>(fcap);
    f_area = a.take<T>(fcap); f_fardist = a.take<T>(fcap);
    f_alive = a.take<uint8_t>(fcap);
    ffree.stack = a.take<int32_t>(fcap); ffree.cap = fcap;
    segcap = 2 * int64_t(n) + 64;
    segbuf[0] = a.take<Rec>(segcap); segbuf[1] = a.take<Rec>(segcap);
    orphcap = n + 64;
    o_x = a.take<T>(orphcap); o_y = a.take<T>(orphcap); o_z = a.take<T>(orphcap); o_i = a.take<int32_t>(orphcap);
    o_face = a.take<int32_t>(orphcap); o_dist = a.take<T>(orphcap);
    w_cnt = a.take<int32_t>(fcap);
    v_mark = a.take<int32_t>(n); v_readded = a.take<uint8_t>(n);
    heapcap = 2 * fcap + 64;
    heap = a.take<HeapEntry>(heapcap);
    f_ver = a.take<int32_t>(fcap);
    stk_face = a.take<int32_t>(fcap); stk_end = a.take<int32_t>(fcap); stk_cur = a.take<int32_t>(fcap);
    vis = a.take<int32_t>(fcap);
    hz = a.take<int32_t>(ecap); hz_a = a.take<int32_t>(ecap); hz_b = a.take<int32_t>(ecap); hz_t = a.take<int32_t>(ecap);
    work = a.take<int32_t>(fcap);
    shared = a.take<int32_t>(ecap);
    j_edge = a.take<JEdge>(kJournalEdges); j_face = a.take<JFace>(kJournalFaces); j_vert = a.take<int32_t>(kJournalVerts);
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
    if (fresh) f_ver[f] = 0;  // versions keep growing across reuse of the slot
    f_alive[f] = 1; f_seg[f] = 0; f_cnt[f] = 0; f_far[f] = -1; f_fardist[f] = T(0);
    f_visit[f] = -1; f_nvis[f] = -1; f_work[f] = -1;
    return f;
  }

  // ---- conflict lists
  // Signed distance of point i above face f, measured from the face centroid: n . (p - c).
  T dist(int32_t f, int32_t i) const { return dot(f_n[f], p[i] - f_c[f]); }
  T dist_point(int32_t f, Vec3<T> q) const { return dot(f_n[f], q - f_c[f]); }

  void set_orphan(int32_t k, Vec3<T> q, int32_t i) { o_x[k] = q.x; o_y[k] = q.y; o_z[k] = q.z; o_i[k] = i; }
  Vec3<T> orphan_q(int32_t k) const { return {o_x[k], o_y[k], o_z[k]}; }
  void push_orphan(int32_t i) {
    if (norph >= orphcap) { set_error("orphan buffer full"); return; }
    set_orphan(norph++, p[i], i);
    ++count.orphans;
  }
  // Moves the whole segment of f (conflict and coplanar points) to the orphans, skipping `except`.
  void dump_conflicts(int32_t f, int32_t except = -1) {
    const Rec* r = seg + f_seg[f];
    const int32_t c = f_cnt[f];
    if (norph + int64_t(c) > orphcap) { set_error("orphan buffer full"); return; }
    for (int32_t k = 0; k < c; ++k) {
      if (r[k].i == except) continue;
      set_orphan(norph++, r[k].q, r[k].i);
    }
    count.orphans += c;
    clear_conflicts(f);
  }
  void clear_conflicts(int32_t f) {
    f_cnt[f] = 0; f_far[f] = -1; f_fardist[f] = T(0);
    ++f_ver[f];
  }
  // A big visible face's records when it is deleted (more than kKeepCoplanar; smaller ones are
  // dumped whole, as before): its conflict points (more than eps above it) go to the orphans, its
  // coplanar points (within eps of its plane) are dropped. The faces that replace it (the eye's
  // cone) lie on or above every point of it, so such a point stays within eps of the new faces'
  // planes (its height above a plane of the cone is at most its height above the face the cone
  // covers); later merges can tilt them, which the final containment pass re-checks in double.
  // Re-testing them made each iteration cost O(N) once a few big merged faces held most points
  // as coplanar (a 147k-point needle capsule far off the origin: 26k iterations, 1.1e9 orphans,
  // 17 s; Qhull 0.05 s). Dropping them for every face was measured worse on campaign inputs
  // (talk/float32, 6950 cases: failed 169 -> 156 but error cases 134 -> 148); with the bound,
  // 12 of the 6950 outcomes change (failed 169, error cases 135).
  // (`exact` and safety_nets off, for mutants and their baselines, keep the talk's dump.)
  void dump_visible(int32_t f, int32_t except) {
    const int32_t c = f_cnt[f];
    if (exact || !safety_nets || c <= kKeepCoplanar) { dump_conflicts(f, except); return; }
    const Rec* r = seg + f_seg[f];
    if (norph + int64_t(c) > orphcap) { set_error("orphan buffer full"); return; }
    const T nx = f_n[f].x, ny = f_n[f].y, nz = f_n[f].z, cx = f_c[f].x, cy = f_c[f].y, cz = f_c[f].z;
    int32_t moved = 0;
    for (int32_t k = 0; k < c; ++k) {
      if (r[k].i == except) continue;
      const T d = nx * (r[k].q.x - cx) + ny * (r[k].q.y - cy) + nz * (r[k].q.z - cz);
      if (!(d > eps)) continue;
      set_orphan(norph++, r[k].q, r[k].i);
      ++moved;
    }
    count.orphans += moved;
    clear_conflicts(f);
  }
  // Removes point i from face f's segment and re-elects f's farthest conflict point (an eye that
  // is not added because it coincides with a hull vertex). `is_out(f, i, d)` is the caller's
  // outside test (fat plane or exact).
  template <class Out>
  void drop_point(int32_t f, int32_t i, Out is_out) {
    Rec* r = seg + f_seg[f];
    for (int32_t k = 0; k < f_cnt[f]; ++k)
      if (r[k].i == i) { r[k] = r[f_cnt[f] - 1]; --f_cnt[f]; break; }
    refresh_far(f, is_out);
  }
  // Removes every record of a point forced back since the last call (force_conflict: forced_to[i]
  // is the face it was forced onto, or -1) from the other faces, and forgets the forcing. When the main loop ends no point is
  // outside any face, but a point within a face's fat plane stays on it as a coplanar record; the
  // pass may force that point onto another face, and a record left behind outlives its becoming a
  // vertex: it can be taken as an eye again, whose fan pinches the surface at a vertex it already
  // has (seed 7, talk/float32, lens 4621: Euler characteristic 0 at the final check).
  template <class Out>
  void drop_other_records(Out is_out) {
    if (nforced_points == 0) return;
    for (int32_t f = 0; f < ffree.bump; ++f) {
      if (!f_alive[f]) continue;
      Rec* r = seg + f_seg[f];
      bool far_gone = false, changed = false;
      for (int32_t k = 0; k < f_cnt[f];) {
        const int32_t t = forced_to[size_t(r[k].i)];
        if (t < 0 || t == f) { ++k; continue; }
        far_gone |= r[k].i == f_far[f];
        r[k] = r[--f_cnt[f]];
        changed = true;
      }
      if (far_gone) refresh_far(f, is_out);
      else if (changed) ++f_ver[f];
    }
    std::fill(forced_to.begin(), forced_to.end(), -1);
    nforced_points = 0;
  }
  std::vector<int32_t> forced_to;  // per point: the face force_conflict put it on, or -1
  int32_t nforced_points = 0;
  // Face f's farthest outside point found again among its records (is_out: the outside test and
  // its distance), a new version of f, and f back on the eye heap when it has one.
  template <class Out>
  void refresh_far(int32_t f, Out is_out) {
    const Rec* r = seg + f_seg[f];
    f_far[f] = -1;
    f_fardist[f] = T(0);
    for (int32_t k = 0; k < f_cnt[f]; ++k) {
      T d;
      if (is_out(f, r[k].i, d) && (f_far[f] < 0 || d > f_fardist[f])) { f_far[f] = r[k].i; f_fardist[f] = d; }
    }
    ++f_ver[f];
    if (f_far[f] >= 0) heap_push(f);
  }
  // Appends point i to face f's segment as its (new) farthest conflict point; false when the
  // segment buffers are full. Used by the final containment pass to re-insert a point.
  bool force_conflict(int32_t f, int32_t i, T d) {
    if (segbump + f_cnt[f] + 1 > segcap) compact_segments();
    if (segbump + f_cnt[f] + 1 > segcap) return false;
    Rec* dst = seg + segbump;
    const Rec* src = seg + f_seg[f];
    for (int32_t k = 0; k < f_cnt[f]; ++k) dst[k] = src[k];
    f_seg[f] = int32_t(segbump);
    dst[f_cnt[f]].q = p[i];
    dst[f_cnt[f]].i = i;
    ++f_cnt[f];
    segbump += f_cnt[f];
    f_far[f] = i;
    f_fardist[f] = d;
    ++f_ver[f];
    heap_push(f);
    // after the loop (containment passes): growing the vector here is no per-iteration allocation
    if (forced_to.empty()) forced_to.assign(size_t(n), -1);
    forced_to[size_t(i)] = f;
    ++nforced_points;
    return true;
  }
  // ---- eye heap
  void heap_push(int32_t f) {
    if (nheap == heapcap) heap_rebuild();
    heap_insert({f_fardist[f], f, f_ver[f]});
  }
  // Appends x and sifts it up (room for it is the caller's concern).
  void heap_insert(const HeapEntry x) {
    int32_t k = nheap++;
    while (k > 0) {
      const int32_t up = (k - 1) / 2;
      if (!(heap[up].d < x.d)) break;
      heap[k] = heap[up];
      k = up;
    }
    heap[k] = x;
  }
  void heap_pop() {
    const HeapEntry x = heap[--nheap];
    int32_t k = 0;
    for (;;) {
      int32_t c = 2 * k + 1;
      if (c >= nheap) break;
      if (c + 1 < nheap && heap[c].d < heap[c + 1].d) ++c;
      if (!(x.d < heap[c].d)) break;
      heap[k] = heap[c];
      k = c;
    }
    if (nheap > 0) heap[k] = x;
  }
  bool heap_valid(const HeapEntry& h) const { return f_alive[h.f] && f_ver[h.f] == h.ver && f_far[h.f] >= 0; }
  // Drops stale entries: at most one live entry per face remains, so this always makes room.
  void heap_rebuild() {
    int32_t m = 0;
    for (int32_t k = 0; k < nheap; ++k)
      if (heap_valid(heap[k])) heap[m++] = heap[k];
    nheap = 0;
    // re-insert from the compacted prefix: entry k is read before any write reaches index k
    for (int32_t k = 0; k < m; ++k) heap_insert(heap[k]);
  }
  // Copies every live segment to the other buffer, densely.
  void compact_segments() {
    Rec* dst = segbuf[seg == segbuf[0] ? 1 : 0];
    int64_t pos = 0;
    for (int32_t f = 0; f < ffree.bump; ++f) {
      if (!f_alive[f] || f_cnt[f] == 0) continue;
      const Rec* src = seg + f_seg[f];
      for (int32_t k = 0; k < f_cnt[f]; ++k) dst[pos + k] = src[k];
      f_seg[f] = int32_t(pos);
      pos += f_cnt[f];
    }
    seg = dst;
    segbump = pos;
    seglimit = std::min<int64_t>(segcap, std::max<int64_t>(int64_t(1) << 16, 2 * pos));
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
