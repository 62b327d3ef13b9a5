// Face merging across non-convex edges, and the topological repairs it needs.
//
// The talk, "Quickhull 3D: Invariants": an edge is convex when the centroid of each adjacent face
// lies below the other face's fat plane (both tests, distance < -eps); otherwise it is concave or
// coplanar and the two faces are merged into one convex polygon ("Merging Coplanar Faces"). The
// half-edge surgery is the talk's "Face Merging" slide (set edge reference, absorb face, link
// edges), extended as in J. Lloyd's QuickHull3D (Face.mergeAdjacentFace) to faces that share a run
// of several consecutive edges.
//
// Topological repair ("Fixing Topological Errors (1)-(4)"): after a merge, a vertex v where the
// merged face's incoming and outgoing edges have the same opposite face O has only two faces.
//  - O is a triangle: O is redundant; delete it and v, and let the merged face's edge cross to
//    O's third edge's twin (case 1/2).
//  - O has more vertices: extend O's edge over v and delete the other one, deleting v (case 3/4).
// Either way the face planes involved are rebuilt and the edge loops stay closed.
//
// Large merge cycles ("Large Merge Cycles (2)"): with merge_larger, a first pass merges only what
// is non-convex with respect to the larger face's plane (the most stable one), a second pass
// merges anything non-convex either way. With keep_plane, a merged face keeps whichever of the two
// planes has the smaller maximum distance to the other face's vertices instead of a rebuilt one.
#pragma once
#include <cmath>
#include <utility>

#include "classify.h"
#include "mesh.h"
#include "newell.h"
#include "vertex_removal.h"

namespace qh {

enum class MergeTest { LargerFace, Either };

// Coplanar merges keep every vertex of the merged face within this many eps of its plane (the
// oracles' planarity bound is k = 2 from the best-fit plane; validate() checks the same).
constexpr double kMergeFlatKeep = 1.5;

// Max |distance| of face g's vertices to face f's plane.
template <class T>
T max_offset(const State<T>& S, int32_t f, int32_t g) {
  T m = 0;
  int32_t e = S.f_edge[g];
  do {
    T d = std::fabs(S.dist(f, S.e_head[e]));
    if (d > m) m = d;
    e = S.e_next[e];
  } while (e != S.f_edge[g]);
  return m;
}

template <class T>
T tri_area2(const State<T>& S, const int32_t* t) {
  return length2(cross(S.p[t[1]] - S.p[t[0]], S.p[t[2]] - S.p[t[0]]));
}

// Squared doubled area of triangle t from the exactly computed (then rounded) cross product of
// the original coordinates: zero exactly when the three points are collinear.
template <class T>
double tri_area2d(const State<T>& S, const int32_t* t) {
  double x[3];
  exact::cross_rounded(S.pd + 3 * size_t(t[0]), S.pd + 3 * size_t(t[1]), S.pd + 3 * size_t(t[2]), x);
  return x[0] * x[0] + x[1] * x[1] + x[2] * x[2];
}

// exact: the reference triangle of a merged face, three of its vertices spanning the largest
// area found by a linear scan (v0, the vertex farthest from it, the vertex farthest from that
// line). An exactly collinear reference triple makes orient3d 0 for every point -- everything
// "coplanar", wrong merges and lost vertices -- so a degenerate triple is never kept when the
// face has a better one.
template <class T>
void pick_reference(State<T>& S, int32_t f) {
  auto P = [&](int32_t v) { return Vec3<double>{S.pd[3 * size_t(v)], S.pd[3 * size_t(v) + 1], S.pd[3 * size_t(v) + 2]}; };
  const int32_t e0 = S.f_edge[f];
  const int32_t v0 = S.e_head[e0];
  int32_t v1 = -1, v2 = -1, e = e0, guard = 0;
  double b1 = 0, b2 = 0;
  do {
    const double d = length2(P(S.e_head[e]) - P(v0));
    if (d > b1) { b1 = d; v1 = S.e_head[e]; }
    e = S.e_next[e];
  } while (e != e0 && ++guard <= S.ecap);
  if (v1 < 0) return;
  e = e0; guard = 0;
  do {
    const double d = length2(cross(P(v1) - P(v0), P(S.e_head[e]) - P(v0)));
    if (d > b2) { b2 = d; v2 = S.e_head[e]; }
    e = S.e_next[e];
  } while (e != e0 && ++guard <= S.ecap);
  if (v2 < 0) return;
  int32_t cand[3] = {v0, v1, v2};
  // keep the face's orientation: the triple must be CCW seen from outside (interior below)
  if (interior_side_exact(S, v0, v1, v2) > 0) std::swap(cand[1], cand[2]);
  int32_t* ft = S.f_tri + 3 * size_t(f);
  if (tri_area2d(S, cand) > tri_area2d(S, ft)) { ft[0] = cand[0]; ft[1] = cand[1]; ft[2] = cand[2]; }
}

// ---- undo log of a tentative merge (a choice beyond the talk)
// A coplanar merge (and, with `exact`, an exactly coplanar one) is optional: the edge it removes
// is convex within the plane thickness, so leaving it is a valid hull. Its topological repairs
// can still chain into a dead end on nearly flat input -- every face around the merged one
// collapses, a face ends as a 2-gon, two faces end sharing two separate runs (fuzz: triangle_fan
// 11 points, float32 talk, all of whose faces folded into a two-triangle "pillow"). Such a merge
// is undone and refused: journal_edge/journal_face record each edge/face before merge_adjacent
// and connect_edges write to it, journal_undo restores them in reverse order. The conflict points
// the merge moved to the orphans stay there (they are repartitioned with the others; every face
// the undo revived is put on the work list so they can go back to it). A concave merge is not
// optional and never undone: its dead end still ends the build as "failed".
template <class T>
void journal_begin(State<T>& S) {
  S.j_on = true;
  S.j_overflow = false;
  S.nj_edge = S.nj_face = S.nj_vert = 0;
  S.j_etop = S.efree.top;
  S.j_ftop = S.ffree.top;
  S.j_count = S.count;
}
template <class T>
void journal_edge(State<T>& S, int32_t e) {
  if (S.tlog) S.tlog->edges.push_back({e, S.e_twin[e], S.e_next[e], S.e_prev[e], S.e_face[e], S.e_head[e], S.e_alive[e]});
  if (!S.j_on) return;
  if (S.nj_edge >= State<T>::kJournalEdges) { S.j_overflow = true; return; }
  S.j_edge[S.nj_edge++] = {e, S.e_twin[e], S.e_next[e], S.e_prev[e], S.e_face[e], S.e_head[e], S.e_alive[e]};
}
template <class T>
void journal_face(State<T>& S, int32_t f) {
  if (S.tlog) S.tlog_face(f);
  if (!S.j_on) return;
  if (S.nj_face >= State<T>::kJournalFaces) { S.j_overflow = true; return; }
  typename State<T>::JFace& r = S.j_face[S.nj_face++];
  r.f = f; r.edge = S.f_edge[f];
  for (int k = 0; k < 3; ++k) r.tri[k] = S.f_tri[3 * size_t(f) + k];
  r.n = S.f_n[f]; r.c = S.f_c[f]; r.area = S.f_area[f]; r.alive = S.f_alive[f];
}
// A vertex a repair deletes; `pushed`: it goes to the orphans (at slot norph).
template <class T>
void journal_vertex(State<T>& S, int32_t v, bool pushed) {
  if (S.tlog) S.tlog->verts.emplace_back(v, S.v_readded[v]);
  if (!S.j_on) return;
  if (S.nj_vert + 2 > State<T>::kJournalVerts) { S.j_overflow = true; return; }
  S.j_vert[S.nj_vert++] = v;
  S.j_vert[S.nj_vert++] = pushed ? S.norph : -1;
}
// True when the merge since journal_begin could be undone (and was).
template <class T>
bool journal_undo(State<T>& S) {
  S.j_on = false;
  if (S.j_overflow) return false;
  for (int32_t k = S.nj_edge - 1; k >= 0; --k) {
    const auto& r = S.j_edge[k];
    S.e_twin[r.e] = r.twin; S.e_next[r.e] = r.next; S.e_prev[r.e] = r.prev; S.e_face[r.e] = r.face; S.e_head[r.e] = r.head; S.e_alive[r.e] = r.alive;
  }
  for (int32_t k = S.nj_face - 1; k >= 0; --k) {
    const auto& r = S.j_face[k];
    S.f_edge[r.f] = r.edge;
    for (int q = 0; q < 3; ++q) S.f_tri[3 * size_t(r.f) + q] = r.tri[q];
    S.f_n[r.f] = r.n; S.f_c[r.f] = r.c; S.f_area[r.f] = r.area; S.f_alive[r.f] = r.alive;
  }
  // the repaired vertices are vertices again: out of the orphans (newest first, so a swap with
  // the last record never moves another of them) and free to be repaired once more
  for (int32_t k = S.nj_vert - 2; k >= 0; k -= 2) {
    const int32_t o = S.j_vert[k + 1];
    if (o < 0 || o >= S.norph || S.o_i[o] != S.j_vert[k]) continue;  // not pushed (or the push failed)
    S.v_readded[S.j_vert[k]] = 0;
    --S.norph;
    S.set_orphan(o, S.orphan_q(S.norph), S.o_i[S.norph]);
  }
  // only releases happened since journal_begin: the stacks below the saved tops are untouched
  S.efree.top = S.j_etop;
  S.ffree.top = S.j_ftop;
  const int64_t orphans = S.count.orphans, exact_tests = S.count.exact_tests;
  S.count = S.j_count;
  S.count.orphans = orphans;
  S.count.exact_tests = exact_tests;
  ++S.count.merges_refused;
  S.error = nullptr;
  for (int32_t k = 0; k < S.nj_face; ++k)
    if (S.f_alive[S.j_face[k].f]) S.add_work(S.j_face[k].f);
  return true;
}
template <class T>
void journal_end(State<T>& S) { S.j_on = false; }

// Links hp -> h at their shared vertex v, repairing v when it is left with two faces.
template <class T>
void connect_edges(State<T>& S, int32_t hp, int32_t h) {
  const int32_t O = S.opposite_face(h);
  if (S.opposite_face(hp) != O || S.mutant == kSkipRepair) {
    journal_edge(S, hp); journal_edge(S, h);
    S.e_next[hp] = h;
    S.e_prev[h] = hp;
    return;
  }
  const int32_t f = S.e_face[h];
  if (O == f && S.e_twin[hp] == h) {
    // Beyond the talk: every face around v was merged into f (a chain of triangle repairs
    // around a vertex of degree >= 4, fuzz: cylinder, 124 points, float32 talk), so f's loop
    // runs out to v and straight back (a slit): hp = a -> v, h = v -> a, twins of each other.
    // v is inside f: drop both edges and v; the merge loop then looks at a, which may now be a
    // two-face vertex or the tip of a shorter slit in turn.
    const int32_t pp = S.e_prev[hp], nn = S.e_next[h];
    if (pp == h || nn == hp || pp == nn) { S.set_error("repair: a slit spans its whole face"); return; }
    if (S.j_on && S.v_readded[S.e_head[hp]] == State<T>::kReinserted) { S.set_error("repair: a tentative merge deletes a re-inserted point"); return; }
    journal_face(S, f);
    journal_edge(S, pp); journal_edge(S, nn); journal_edge(S, hp); journal_edge(S, h);
    if (S.f_edge[f] == hp || S.f_edge[f] == h) S.f_edge[f] = nn;
    S.e_next[pp] = nn;
    S.e_prev[nn] = pp;
    S.free_edge(hp);
    S.free_edge(h);
    const int32_t v = S.e_head[hp];
    const bool readd = !S.v_readded[v];
    journal_vertex(S, v, readd);
    if (readd) { S.v_readded[v] = 1; S.push_orphan(v); }
    ++S.count.repairs_edge;
    return;
  }
  if (!S.f_alive[O] || O == f) { S.set_error("topological repair found a dead or self-adjacent face"); return; }
  // A point the final containment pass had to put back (the loop lost it once: a repair deleted
  // it while it stuck out) is not deleted again by an optional merge: that merge is a dead end
  // and undone (merge_one). Without this the same coplanar merge deleted the same eye in every
  // containment round and the build ended "failed" with it 2-3 eps outside (fuzz:
  // coincident_pairs, 6 points, float32 talk). A concave merge still deletes it (not optional).
  if (S.j_on && S.v_readded[S.e_head[hp]] == State<T>::kReinserted) { S.set_error("repair: a tentative merge deletes a re-inserted point"); return; }
  journal_face(S, f);
  if (S.f_edge[f] == hp) S.f_edge[f] = h;
  const int32_t th = S.e_twin[h], thp = S.e_twin[hp];
  // v leaves the hull; it is an input point that may stick out up to ~eps beyond the repaired
  // faces, so it is repartitioned with the orphans instead of being forgotten -- once: if the same
  // configuration deletes it again it is dropped (re-adding it forever would livelock).
  const int32_t v = S.e_head[hp];
  const bool readd = !S.v_readded[v];
  journal_vertex(S, v, readd);
  if (readd) { S.v_readded[v] = 1; S.push_orphan(v); }
  int32_t hopp;
  if (S.face_size(O) == 3) {
    // case 1: O = (twin h, twin hp, third); h takes over the third edge's twin.
    const int32_t third = S.e_prev[th];
    hopp = S.e_twin[third];
    journal_face(S, O);
    journal_edge(S, th); journal_edge(S, thp); journal_edge(S, third);
    S.kill_face(O);
    S.free_edge(th); S.free_edge(thp); S.free_edge(third);
    ++S.count.repairs_triangle;
    // O's conflict points are orphans now and O's area is f's and its neighbour's across the
    // third edge; that neighbour may be an old face outside this iteration's work list, and a
    // point above it but above no work face was dropped as inside (fuzz: clustered icosahedron,
    // 120 points, exact/float64 lost a whole corner cluster). Let it compete for them.
    S.add_work(S.e_face[hopp]);
  } else {
    if (S.error) return;
    // case 2: extend twin(hp) backwards over v, dropping twin(h) from O.
    hopp = thp;  // == next(th)
    journal_face(S, O);
    if (S.f_edge[O] == th) S.f_edge[O] = hopp;
    const int32_t pp = S.e_prev[th];
    journal_edge(S, hopp); journal_edge(S, pp); journal_edge(S, th);
    S.e_prev[hopp] = pp;
    S.e_next[pp] = hopp;
    S.free_edge(th);
    ++S.count.repairs_edge;
    compute_plane(S, O);
    S.dump_conflicts(O);  // its plane moved: let its points be repartitioned
    S.add_work(O);
  }
  // h now starts where hp started.
  const int32_t pp = S.e_prev[hp];
  journal_edge(S, h); journal_edge(S, pp); journal_edge(S, hopp); journal_edge(S, hp);
  S.e_prev[h] = pp;
  S.e_next[pp] = h;
  S.e_twin[h] = hopp;
  S.e_twin[hopp] = h;
  S.free_edge(hp);
}

// A triangle repair can leave a neighbouring vertex of f with two faces in turn (it had f, the
// deleted triangle and one more): repair until no vertex of f has two faces, as every repair
// removes a vertex this ends. (Lloyd's QuickHull3D repeats connectHalfEdges the same way.)
// Returns the face the repairs end on (f, or the neighbour a redundant triangle f was folded
// into); S.error on a dead end.
template <class T>
int32_t repair_two_face_vertices(State<T>& S, int32_t f) {
  if (S.mutant == kSkipRepair) return f;
  for (int32_t guard = 0; guard <= S.ecap && !S.error; ++guard) {
    const int32_t e0 = S.f_edge[f];
    int32_t e = e0, found = -1, steps = 0;
    do {
      if (S.opposite_face(e) == S.opposite_face(S.e_next[e])) { found = e; break; }
      e = S.e_next[e];
    } while (e != e0 && ++steps <= S.ecap);
    if (found < 0) break;
    if (S.face_size(f) <= 3) {
      // f is a triangle sharing two edges with X: f is the redundant one. Repair from X's side
      // (case 1 deletes the triangle f) and carry on with X.
      const int32_t X = S.opposite_face(found);
      const int32_t hp = S.e_twin[S.e_next[found]], h = S.e_twin[found];
      if (S.e_next[hp] != h) { S.set_error("repair: two-face vertex with unlinked edges"); return f; }
      connect_edges(S, hp, h);
      if (S.error) return f;
      if (S.f_alive[f]) { S.set_error("repair of a redundant triangle left it alive"); return f; }
      f = X;
      if (S.face_size(f) < 3) { S.set_error("repair left a face with fewer than 3 edges"); return f; }
      continue;
    }
    connect_edges(S, found, S.e_next[found]);
  }
  return f;
}

// Merges the face across edge hadj into face f (the talk's "Face Merging" slide).
template <class T>
void merge_adjacent(State<T>& S, int32_t f, int32_t hadj) {  // f may end as another face (see repairs)
  const int32_t g = S.opposite_face(hadj);
  const int32_t f_in = f;
  // keep_plane: choose the plane before the topology changes
  bool take_g_plane = false;
  if (S.keep_plane && !S.exact) take_g_plane = max_offset(S, g, f) < max_offset(S, f, g);
  Vec3<T> gn = S.f_n[g];
  int32_t gtri[3] = {S.f_tri[3 * g], S.f_tri[3 * g + 1], S.f_tri[3 * g + 2]};
  // exact: the merged face is planar when both were and g's plane is f's (its triple lies in f's
  // plane). Repairs only remove vertices, which keeps a face planar.
  bool planar = S.exact && (S.f_alive[f] & kExactPlanar) && (S.f_alive[g] & kExactPlanar);
  for (int k = 0; k < 3 && planar; ++k) planar = exact_side(S, f, gtri[k]) == 0;

  RunEnds run;
  const bool run_ends = shared_run_ends(S, hadj, run);
  const int32_t adj_prev = run.adj_prev, adj_next = run.adj_next, opp_prev = run.opp_prev, opp_next = run.opp_next;
  // shared run in f: next(adj_prev) .. prev(adj_next), twins in g
  if (!run_ends || S.f_edge[g] < 0 || !S.f_alive[g] || g == f) {
    S.set_error("merge across an edge with a broken neighbour");
    return;
  }
  int32_t ns = 0;
  for (int32_t e = S.e_next[adj_prev]; e != adj_next; e = S.e_next[e]) {
    if (ns + 2 > S.ecap) { S.set_error("merge: shared run does not end"); return; }
    S.shared[ns++] = e;
    S.shared[ns++] = S.e_twin[e];
  }
  journal_face(S, f);
  journal_face(S, g);
  int32_t guard = 0;
  for (int32_t e = opp_next; e != S.e_next[opp_prev]; e = S.e_next[e]) {
    if (++guard > S.ecap) { S.set_error("merge: absorbed face loop does not close"); return; }
    journal_edge(S, e);
    S.e_face[e] = f;
  }
  S.f_edge[f] = adj_next;
  // g's conflicts are orphans now; g disappears (its edges are re-owned or freed below)
  S.dump_conflicts(g);
  S.f_alive[g] = 0;
  S.ffree.release(g);

  connect_edges(S, opp_prev, adj_next);
  if (S.error) return;
  connect_edges(S, adj_prev, opp_next);
  if (S.error) return;
  for (int32_t k = 0; k < ns; ++k) { journal_edge(S, S.shared[k]); S.free_edge(S.shared[k]); }
  ++S.count.merges;
  f = repair_two_face_vertices(S, f);
  if (S.error) return;
  if (S.face_size(f) < 3) { S.set_error("merge left a face with fewer than 3 edges"); return; }

  journal_face(S, f);  // f may be another face now (a repair carried on with its neighbour)
  if (S.exact && f == f_in) S.f_alive[f] = planar ? uint8_t(1 | kExactPlanar) : uint8_t(1);  // else f is a neighbour a repair carried on with
  Vec3<T> fn = S.f_n[f];
  compute_plane(S, f);
  if (S.keep_plane && !S.exact && f == f_in) S.f_n[f] = take_g_plane ? gn : fn;  // centroid is the merged one
  if (S.exact) {
    int32_t* ft = S.f_tri + 3 * size_t(f);
    if (f == f_in && tri_area2d(S, gtri) > tri_area2d(S, ft)) { ft[0] = gtri[0]; ft[1] = gtri[1]; ft[2] = gtri[2]; }
    pick_reference(S, f);
  }
  S.dump_conflicts(f);
  S.add_work(f);
}

// Exact side of face g's vertices against face f's reference plane: +1 if some vertex is above
// (concave), 0 if all lie exactly in it (coplanar), -1 otherwise (convex). Every vertex is
// tested because polygons can have vertices exactly on the line of the shared edge, and those
// say nothing about the dihedral angle.
template <class T>
int exact_face_side(State<T>& S, int32_t f, int32_t g) {
  int side = 0;
  const int32_t e0 = S.f_edge[g];
  int32_t e = e0, guard = 0;
  do {
    const int s = exact_side(S, f, S.e_head[e]);
    if (s > 0) return 1;
    if (s < 0) side = -1;
    e = S.e_next[e];
  } while (e != e0 && ++guard <= S.ecap);
  return side;
}

// exact_face_side for faces f and g that share an edge, as the merge test uses it. When both are
// exactly planar (kExactPlanar) their planes meet in the line of the shared edge, and g, a convex
// polygon with an edge on that line, lies on one side of it in its own plane: all of g's vertices
// off the line have one sign against f's plane, and g's reference triple, never collinear, has
// such a vertex. The shared edge's endpoints a, b (vertices of planar f) are skipped: they are
// in f's plane, and testing points exactly in a plane is orient3d's slow, exact path.
// At most three tests instead of one per vertex of g: scanning every vertex cost O(|f|)
// per edge of a big face f, O(|f|^2) per merge_one into it, and a 994-point cone_disk (fuzz seed
// 8, case 2373) took 3 s and 3.3e8 exact tests, merging each new circle point into the disk.
// (validate() keeps the full scan: it checks, it does not assume.)
template <class T>
int exact_edge_side(State<T>& S, int32_t f, int32_t g, int32_t a, int32_t b) {
  if (!(S.f_alive[f] & kExactPlanar) || !(S.f_alive[g] & kExactPlanar)) return exact_face_side(S, f, g);
  int side = 0;
  for (int k = 0; k < 3; ++k) {
    const int32_t v = S.f_tri[3 * size_t(g) + k];
    if (v == a || v == b) continue;
    const int s = exact_side(S, f, v);
    if (s > 0) return 1;
    if (s < 0) side = -1;
  }
  return side;
}

// Exact non-convexity of edge e (both ways, as in the fat test): concave or exactly coplanar.
template <class T>
bool exact_nonconvex(State<T>& S, int32_t e) {
  const int32_t f = S.e_face[e], g = S.opposite_face(e);
  return exact_face_side(S, f, g) >= 0 || exact_face_side(S, g, f) >= 0;
}

// Would merging f and g keep every vertex of both inside the fat plane of the merged face?
// The merged face's Newell normal is the sum of the two faces' Newell vectors (shared edges
// cancel: the vector area is additive), i.e. the area-weighted normal; its centroid is the mean
// of the distinct vertices. A "coplanar" edge is judged by face centroids, which sit at a third
// of a fan triangle's height: an eye 2-6 eps above the old face passes that test, the fan merges
// back into one face, the repair deletes the eye, and the point ends several eps outside the
// hull. Qhull avoids this by keeping such a point as a vertex of a thick facet (its maxoutside
// grows, geom2_r.c qh_check_maxout); we keep the faces apart instead. Concave edges are always
// merged (a concave edge is never a valid hull), so this only ever refuses coplanar merges.
// A refused edge stays coplanar; coplanar_pass.h retries it after the main loop, judged on the
// real merged hull (thick faces up to 1.75 eps), and rolls it back if that fails.
template <class T>
bool merge_is_flat(State<T>& S, int32_t f, int32_t g) {
  Vec3<double> nn;
  if (!merged_normal(S, f, g, nn)) return true;  // zero-area sliver: nothing to tilt
  const int32_t st = ++S.stamp, st2 = ++S.stamp;  // st: seen in f; st2: seen in f and g
  // mean of the distinct vertices, as offsets from one of them (newell.h loop_plane: a plain
  // sum is off by eps far off the origin in double)
  const Vec3<double> base = convert<double>(S.p[S.e_head[S.f_edge[f]]]);
  Vec3<double> c{0, 0, 0};
  int32_t k = 0;
  for (int32_t h : {f, g}) {
    const int32_t e0 = S.f_edge[h];
    int32_t e = e0, guard = 0;
    do {
      const int32_t v = S.e_head[e];
      if (S.v_mark[v] != st && S.v_mark[v] != st2) { S.v_mark[v] = st; c = c + (convert<double>(S.p[v]) - base); ++k; }
      else if (h == g) S.v_mark[v] = st2;
      e = S.e_next[e];
    } while (e != e0 && ++guard <= S.ecap);
  }
  c = base + c * (1.0 / double(k));
  const double eps = double(S.eps);
  const double keep_tol = kMergeFlatKeep * eps;
  const int32_t e0 = S.f_edge[g];
  for (int32_t h : {f, g}) {
    const int32_t h0 = S.f_edge[h];
    int32_t e = h0, guard = 0;
    do {
      const int32_t v = S.e_head[e];
      const double d = dot(nn, convert<double>(S.p[v]) - c);
      if (std::fabs(d) > keep_tol) return false;
      if (d > eps && S.v_mark[v] == st2) {
        // a shared vertex with three faces (f, g and one more) is deleted by the repair: it must
        // not end more than eps above the merged face
        int32_t deg = 0, x = e, g2 = 0;
        do { ++deg; x = S.e_twin[S.e_next[x]]; } while (x != e && ++g2 <= S.ecap);
        if (deg <= 3) return false;
      }
      e = S.e_next[e];
    } while (e != h0 && ++guard <= S.ecap);
  }
  (void)e0;
  return true;
}

// `exact`: do both faces have the interior strictly below their reference planes (validate()'s
// outward test)? An inverted face is only removed by merging it away, so that merge is never
// refused. (Under fat planes the interior point of a hull a few eps thick says little, and
// refusing is measured to be the better choice there: a refused merge that leaves an inverted
// face ends as an honest "failed" at the final check.)
template <class T>
bool faces_outward_exact(State<T>& S, int32_t f, int32_t g) {
  for (int32_t h : {f, g}) {
    const int32_t* t = S.f_tri + 3 * size_t(h);
    if (interior_side_exact(S, t[0], t[1], t[2]) >= 0) return false;
  }
  return true;
}

// Reflex corners a coplanar merge may leave (eps): the oracles fail from 2 (and warn from 1).
constexpr double kReflexMerge = 2.0;

// Deepest reflex corner of face f in its own (double Newell) plane: how far a corner V lies
// inside the line through its neighbours A, B, measured as -(V-A)x(B-A).n over the longest side
// of the triangle A V B (never more than the distance to the line; a spike whose neighbours
// nearly coincide is not called reflex) -- the convexity oracle's measure. With last_plane, the
// double normal and corner count compute_plane left for f (mesh.h plane_face) when it is f's,
// instead of summing the loop again.
template <class T>
double max_reflex(const State<T>& S, int32_t f, bool last_plane = false) {
  Vec3<double> nn, c;
  int32_t k;
  if (last_plane && S.plane_face == f) {
    nn = S.plane_nn;
    k = S.plane_k;
  } else {
    k = loop_plane<double>(S, f, nn, c);
  }
  if (k <= 3) return 0;
  const double len = length(nn);
  if (!(len > 0)) return 0;
  return worst_corner(S, f, nn * (1.0 / len), nullptr);
}

// Deepest reflex corner (input units) of the two corners a merge of g into f across hadj creates
// where the shared run ends, in the plane merge_is_flat predicts for the merged face (the
// area-weighted normal). A corner whose vertex the repair deletes (its in- and out-edge then
// border one face) is skipped. These two corners are where a coplanar merge's reflex corner
// comes from (merge_one): testing them first spares the merge and its undo. On a 73k-point thin
// torus, 1.0e6 of 2.3e6 tentative merges were undone for a reflex corner, all but 17 of them at
// a seam corner this finds, and the merge and undo each walk the whole merged loop.
// (vertex_removal.h hidden_fold measures the same two corners of a merge refused earlier.)
template <class T>
double seam_reflex(const State<T>& S, int32_t f, int32_t hadj) {
  RunEnds r;
  Vec3<double> nn;
  if (!merged_normal(S, f, S.opposite_face(hadj), nn) || !shared_run_ends(S, hadj, r)) return 0;
  double worst = 0;
  for (const auto& io : {std::pair<int32_t, int32_t>{r.opp_prev, r.adj_next}, {r.adj_prev, r.opp_next}}) {
    if (S.opposite_face(io.first) == S.opposite_face(io.second)) continue;  // the repair deletes it
    worst = std::max(worst, turn_reflex(S, io.first, io.second, nn));
  }
  return worst;
}

// Would merging g = opposite_face(hadj) into f pinch the merged face: does g have a vertex off
// the shared run that f has too? The two faces then also touch at that vertex, with other faces
// between them around it, and the merged loop visits it twice -- no simple polygon; later
// repairs on such a loop split it or leave edges outside every loop (fuzz seed 9,
// talk/float32, a 162-point float32 icosphere 1.3 eps across: "live edges outside every face
// loop" at the final check, after a coplanar merge of a triangle whose third corner was a
// corner of the other face). A second shared run is found the same way (its vertices are
// off the first run).
template <class T>
bool merge_pinches(State<T>& S, int32_t f, int32_t hadj) {
  RunEnds r;
  if (!shared_run_ends(S, hadj, r)) return true;
  const int32_t st = ++S.stamp;
  const int32_t e0 = S.f_edge[f];
  int32_t e = e0, guard = 0;
  do { S.v_mark[S.e_head[e]] = st; e = S.e_next[e]; } while (e != e0 && ++guard <= S.ecap);
  // g's loop off the run: opp_next .. opp_prev; their heads up to the run's other end
  guard = 0;
  for (e = r.opp_next; e != r.opp_prev && guard <= S.ecap; e = S.e_next[e], ++guard)
    if (S.v_mark[S.e_head[e]] == st) return true;
  return false;
}

// Beyond the talk: a concave merge that would pinch (merge_pinches) cannot be refused. The faces
// between f and g around the pinch -- a pocket the merged face would enclose -- are merged too:
// the union of f, g and every pocket is a disc, and it becomes one face. The pockets are the
// components of the rest of the hull next to f or g that close within kPocketFaces faces (the
// rest of the hull stays outside: when every component closes, the largest one does). Its
// boundary loop is walked around each vertex through the region; vertices strictly inside go
// to the orphans as a repair's do, inner edges and the other faces are freed, and the usual
// repairs follow. Before, such a merge left a loop that visited the pinch vertex twice, and the
// build failed later at a horizon or a repair (fuzz seed 7, talk/float32: a 1223-point needle
// capsule, now ok; a 646-point prism and a 1587-point cone_disk, which still fail later for
// other reasons). Cost: merge_pinches walks f's loop, as compute_plane does after every merge.
// Returns false, with nothing changed, when there is no pocket or the region's boundary is no
// simple loop (the plain merge then runs).
// Uses the horizon's scratch (stk_face, stk_cur, stk_end: free outside horizon_search) and
// S.shared; journals every write, for a coplanar-pass trial's undo.
constexpr int32_t kPocketFaces = 16;
template <class T>
bool merge_with_pockets(State<T>& S, int32_t f, int32_t hadj) {
  const int32_t g = S.opposite_face(hadj);
  const int32_t in = ++S.stamp;  // f_visit: in the region
  int32_t* region = S.stk_face;  // region faces
  int32_t nr = 0;
  S.f_visit[f] = in; region[nr++] = f;
  S.f_visit[g] = in; region[nr++] = g;
  // components next to f or g, each flooded up to kPocketFaces + 1 faces (queue: stk_cur); the
  // closed ones are kept one after another in stk_end and marked `kept` in f_nvis (no later flood
  // reaches them: components are disjoint), open ones (the outside) are dropped
  int32_t* comp = S.stk_end;
  const int32_t kept = ++S.stamp;
  int32_t ncomp_faces = 0, ncomp = 0, best = -1, best_size = -1, open = 0;
  int32_t starts[2 * kPocketFaces + 2], sizes[2 * kPocketFaces + 2];
  for (int32_t r = 0; r < 2; ++r) {
    const int32_t h = region[r], e0 = S.f_edge[h];
    int32_t e = e0, guard = 0;
    do {
      const int32_t seed = S.opposite_face(e);
      e = S.e_next[e];
      if (++guard > S.ecap) return false;
      if (S.f_visit[seed] == in || S.f_nvis[seed] == kept) continue;
      if (ncomp >= 2 * kPocketFaces + 2) return false;
      const int32_t flood = ++S.stamp;  // f_nvis: reached by this flood
      const int32_t start = ncomp_faces;
      int32_t* q = S.stk_cur;
      int32_t head = 0, tail = 0;
      q[tail++] = seed;
      S.f_nvis[seed] = flood;
      while (head < tail && tail <= kPocketFaces) {
        const int32_t x = q[head++];
        const int32_t x0 = S.f_edge[x];
        int32_t y = x0, g2 = 0;
        do {
          const int32_t n = S.opposite_face(y);
          if (S.f_visit[n] != in && S.f_nvis[n] != flood) { S.f_nvis[n] = flood; q[tail++] = n; }
          y = S.e_next[y];
        } while (y != x0 && ++g2 <= S.ecap && tail <= kPocketFaces + 1);
      }
      if (tail > kPocketFaces) { ++open; continue; }
      for (int32_t k = 0; k < tail; ++k) { comp[ncomp_faces++] = q[k]; S.f_nvis[q[k]] = kept; }
      starts[ncomp] = start;
      sizes[ncomp] = tail;
      if (tail > best_size) { best_size = tail; best = ncomp; }
      ++ncomp;
    } while (e != e0);
  }
  // the outside: the open components, or else the largest closed one
  const int32_t pockets = open > 0 ? ncomp : ncomp - 1;
  if (pockets <= 0) return false;
  for (int32_t c = 0; c < ncomp; ++c) {
    if (open == 0 && c == best) continue;
    for (int32_t k = 0; k < sizes[c]; ++k) { S.f_visit[comp[starts[c] + k]] = in; region[nr++] = comp[starts[c] + k]; }
  }
  // the region's boundary: half-edges of region faces whose twin is outside. Each one's successor
  // in the merged loop is found round its head through the region (next_boundary); walked from
  // the first, they must make one simple loop through all of them (stored in order in S.shared)
  auto next_boundary = [&](int32_t x0) {
    int32_t x = S.e_next[x0], guard = 0;
    while (S.f_visit[S.opposite_face(x)] == in && ++guard <= 4 * kPocketFaces) x = S.e_next[S.e_twin[x]];
    return guard > 4 * kPocketFaces ? -1 : x;
  };
  int32_t nb = 0, b0 = -1;
  int32_t* inner = comp + ncomp_faces;  // inner edges (both sides in the region)
  int32_t ni = 0;
  for (int32_t r = 0; r < nr; ++r) {
    const int32_t h = region[r], e0 = S.f_edge[h];
    int32_t e = e0, guard = 0;
    do {
      if (S.f_visit[S.opposite_face(e)] != in) { ++nb; if (b0 < 0) b0 = e; }
      else if (ncomp_faces + ni < S.fcap) inner[ni++] = e;
      else return false;
      e = S.e_next[e];
    } while (e != e0 && ++guard <= S.ecap);
  }
  if (nb < 3 || nb > S.ecap) return false;
  int32_t* loop = S.shared;
  const int32_t vs = ++S.stamp;  // v_mark: on the boundary
  {
    int32_t x = b0, k = 0;
    do {
      if (x < 0 || k >= nb || S.v_mark[S.e_head[x]] == vs) return false;
      S.v_mark[S.e_head[x]] = vs;
      loop[k++] = x;
      x = next_boundary(x);
    } while (x != b0);
    if (k != nb) return false;
  }
  // commit. Vertices strictly inside leave the hull: to the orphans, as a repair's do
  for (int32_t r = 0; r < nr; ++r) journal_face(S, region[r]);
  const int32_t gone = ++S.stamp;
  for (int32_t r = 0; r < nr; ++r) {
    const int32_t h = region[r], e0 = S.f_edge[h];
    int32_t e = e0, guard = 0;
    do {
      const int32_t v = S.e_head[e];
      if (S.v_mark[v] != vs && S.v_mark[v] != gone) {
        S.v_mark[v] = gone;
        const bool readd = !S.v_readded[v];
        journal_vertex(S, v, readd);
        if (readd) { S.v_readded[v] = 1; S.push_orphan(v); }
      }
      e = S.e_next[e];
    } while (e != e0 && ++guard <= S.ecap);
  }
  for (int32_t k = 0; k < nb; ++k) journal_edge(S, loop[k]);
  for (int32_t k = 0; k < ni; ++k) journal_edge(S, inner[k]);
  for (int32_t k = 0; k < nb; ++k) {
    const int32_t x = loop[k], y = loop[(k + 1) % nb];
    S.e_next[x] = y;
    S.e_prev[y] = x;
    S.e_face[x] = f;
  }
  S.f_edge[f] = loop[0];
  for (int32_t r = 0; r < nr; ++r) {
    const int32_t h = region[r];
    if (h == f) continue;
    S.dump_conflicts(h);
    S.f_alive[h] = 0;
    S.ffree.release(h);
  }
  for (int32_t k = 0; k < ni; ++k) S.free_edge(inner[k]);
  S.count.merges += nr - 1;
  ++S.count.pockets_merged;
  return true;
}

// Does face f have more than m edges? (Counts at most m + 1 of them.)
template <class T>
bool face_larger_than(const State<T>& S, int32_t f, int32_t m) {
  const int32_t e0 = S.f_edge[f];
  int32_t e = e0, k = 0;
  do { if (++k > m) return true; e = S.e_next[e]; } while (e != e0);
  return false;
}

// Checks the edges of f and merges across the first non-convex one; true if it merged.
// (Lloyd's doAdjacentMerge.)
template <class T>
bool merge_one(State<T>& S, int32_t f, MergeTest test) {
  const int32_t e0 = S.f_edge[f];
  int32_t e = e0, guard = 0;
  do {
    if (++guard > S.ecap) { S.set_error("merge test: face loop does not close"); return false; }
    const int32_t g = S.opposite_face(e);
    bool merge = false, optional = false;  // optional: coplanar, may be refused (journal_*)
    if (S.exact) {
      // exactly coplanar or concave; also a sliver whose plane is not representable in double
      // (zero Newell normal), which no later plane test could use
      const bool sliver = !(S.f_area[f] > T(0)) || !(S.f_area[g] > T(0));
      const int32_t a = S.tail(e), b = S.e_head[e];
      const int s1 = exact_edge_side(S, f, g, a, b), s2 = s1 > 0 ? 1 : exact_edge_side(S, g, f, a, b);
      merge = s1 >= 0 || s2 >= 0 || sliver;
      optional = merge && !sliver && s1 <= 0 && s2 <= 0 && faces_outward_exact(S, f, g);
    } else {
      const bool vtx = S.mutant == kVertexNotCentroid;
      const T d1 = S.dist_point(f, vtx ? S.p[S.e_head[S.e_next[S.e_twin[e]]]] : S.f_c[g]);  // g's centroid vs f's plane
      const T d2 = S.dist_point(g, vtx ? S.p[S.e_head[S.e_next[e]]] : S.f_c[f]);             // f's centroid vs g's plane
      if (test == MergeTest::Either) {
        merge = S.mutant == kOneWayConvexity ? d1 > -S.eps : (d1 > -S.eps || d2 > -S.eps);
      } else {
        merge = (S.f_area[f] > S.f_area[g] || S.mutant == kOneWayConvexity) ? d1 > -S.eps : d2 > -S.eps;
      }
      optional = merge && !(d1 > S.eps || d2 > S.eps);
      // A coplanar merge that would leave a reflex corner where the shared run ends is refused
      // before anything else (the undo below refuses it too, after the merge and a loop walk).
      if (optional && S.safety_nets && seam_reflex(S, f, e) > kReflexMerge * double(S.eps)) {
        ++S.count.merges_refused;
        e = S.e_next[e];
        continue;
      }
      // coplanar (not concave) edges merge only when the merged face stays within the fat plane
      if (optional && S.safety_nets && !merge_is_flat(S, f, g)) merge = optional = false;
    }
    // an optional merge must leave a simple polygon
    if (optional && S.safety_nets && merge_pinches(S, f, e)) {
      ++S.count.merges_refused;
      e = S.e_next[e];
      continue;
    }
    // a concave merge that would pinch takes the pockets it encloses along (merge_with_pockets)
    if (merge && !optional && S.safety_nets && !S.exact && merge_pinches(S, f, e) && merge_with_pockets(S, f, e)) {
      const int32_t m = repair_two_face_vertices(S, f);
      if (S.error) return true;
      if (S.face_size(m) < 3) { S.set_error("merge left a face with fewer than 3 edges"); return true; }
      journal_face(S, m);
      compute_plane(S, m);
      S.dump_conflicts(m);
      S.add_work(m);
      return true;
    }
    if (merge) {
      // Like the other safety nets, off under a mutant and in its baseline build (the two must
      // differ by the planted bug alone)
      const bool undoable = optional && S.safety_nets;
      // An undoable merge absorbs the smaller face when the other is big: merge_adjacent
      // journals every edge of the face it absorbs, and a journal that overflows cannot undo.
      // Merging a big cone_disk base into a triangle overflowed it (1024 edges), and the merge
      // that had to be undone -- its repair deleted a re-inserted point -- ended the build
      // "failed" (fuzz seed 8, talk/float32, a 1806-point cone_disk).
      const int32_t big = State<T>::kJournalEdges / 4;
      const bool swap = undoable && face_larger_than(S, g, big) && !face_larger_than(S, f, big);
      const int32_t keep = swap ? g : f;
      if (undoable) journal_begin(S);
      merge_adjacent(S, keep, swap ? S.e_twin[e] : e);
      if (undoable) {
        // also undone: a coplanar merge that leaves the merged polygon with a reflex corner
        // (seam_reflex tested its two new corners in the predicted plane; the repairs and the
        // rebuilt plane can still tilt one of them, or another corner, past the bound).
        // merge_adjacent ended with compute_plane(keep) when it is alive (a repair that carries
        // on with a neighbour deletes it): its double normal is the one max_reflex would sum
        const bool bad = S.error || (!S.exact && S.f_alive[keep] && max_reflex(S, keep, true) > kReflexMerge * double(S.eps));
        if (bad && journal_undo(S)) {
          e = S.e_next[e];
          continue;
        }
        journal_end(S);
      }
      return true;
    }
    e = S.e_next[e];
  } while (e != e0);
  return false;
}

// Merges until every edge of every face in the work list is convex. Then folded vertices are
// removed (vertex_removal.h, beyond the talk) and, when some were, the passes run again over the
// faces the collapses changed (bounded: at most kFoldRounds rounds). Removing them in the
// iteration that folds them was measured better than one pass after the main loop (talk/float32,
// 6950 cases: error cases 100 -> 92 and failed 29 -> 30 in the loop, 100 -> 95 and 29 -> 31
// after it; both leave 7 of the 19 reflex-corner cases).
constexpr int kFoldRounds = 3;
template <class T>
void merge_faces(State<T>& S) {
  if (S.mutant == kSkipMerge) return;
  const int passes = S.merge_larger && !S.exact ? 2 : 1;
  const int64_t merges0 = S.count.merges;
  for (int round = 0; round < kFoldRounds; ++round) {
    for (int pass = 0; pass < passes; ++pass) {
      const MergeTest test = (pass == 0 && passes == 2) ? MergeTest::LargerFace : MergeTest::Either;
      for (int32_t k = 0; k < S.nwork; ++k) {  // nwork grows when repairs touch old faces
        const int32_t f = S.work[k];
        int32_t guard = 0;
        while (!S.error && S.f_alive[f] && guard++ < S.fcap && merge_one(S, f, test)) {
        }
        if (S.mutant == kMergeForever && guard > 3) {
          volatile bool again = true;  // planted: a real endless loop after a long merge chain
          while (again) {
          }
        }
        if (S.error) return;
      }
    }
    if (!remove_folds(S, merges0) || S.error) return;
  }
}

}  // namespace qh
