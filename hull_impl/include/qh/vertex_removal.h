// Removal of a folded vertex: a polygon corner that lies deep inside its own face (a choice
// beyond the talk).
//
// How the fold arises (fuzz, talk/float32, seed 7: fuzzy_cube 546 points, lenses of 105-2326):
// an eye v lies within eps of an old face F (so F is not visible) but inside F's outline, and
// more than eps above a neighbour G of F across edge a-b (G is visible; with fat planes that is
// possible when F-G is a nearly flat edge). The new face (a, b, v) is then folded over F -- its
// normal points inward -- and the larger-face merge pass ("Large Merge Cycles (2)") must merge it
// into F (the sliver's own plane calls the edge concave, so the merge is not optional). F's loop
// becomes ... a, v, b ... with v inside F's outline: a reflex corner thousands of eps deep, which
// no later merge removes (merging across the corner's other edges, or folding the sliver into its
// other neighbours, bends the faces 12-80 eps).
//
// v is a point on F, not a vertex of the hull: it is removed by collapsing it into one of its
// neighbours u (the half-edge collapse of mesh simplification, e.g. Hoppe, "Progressive meshes",
// SIGGRAPH 1996, restricted here to the polygon case): the two faces P, Q sharing edge v-u lose v,
// every other face around v has v replaced by u, the edge v-u disappears. F is one of P, Q when u
// is a neighbour of v in F: F's notch (a, v, b) is filled, v ends inside F within eps of its
// plane. Every candidate u is judged on the faces it would produce before anything is written:
// each changed face stays flat (kFoldFlat, or no worse than before), keeps its orientation, has no
// reflex corner beyond kFoldReflexKeep, keeps v within eps below its plane, and no edge of a
// changed face is concave by the talk's fat-plane centroid test; coplanar edges it leaves are
// counted and the candidate leaving the fewest wins (merge_faces then merges them as usual).
// When no candidate passes, the face is left as it was (the oracle then reports the corner).
//
// Used by merge_faces after its passes, on the faces of the work list, fat-plane strategies only
// (`exact` merges only exactly coplanar faces and has no fold), with safety nets on, and by a
// coplanar-pass trial after its merge (coplanar_pass.h try_merge): a collapse journals what it
// writes, edge heads included, so the trial's undo log takes it back. Never inside a journaled
// merge of the main loop (merge_one undoes only merge_adjacent's writes).
#pragma once
#include <algorithm>
#include <cmath>

#include "mesh.h"
#include "newell.h"
#include "vec3.h"

namespace qh {

// The undo journal of a tentative merge and of a coplanar-pass trial (merge.h): a collapse
// records what it writes there.
template <class T> void journal_edge(State<T>& S, int32_t e);
template <class T> void journal_face(State<T>& S, int32_t f);
template <class T> void journal_vertex(State<T>& S, int32_t v, bool pushed);

// A corner deeper than this (eps) is a fold worth removing (the oracles fail from 2 eps). The
// depth is measured in the face's stored plane, not the oracle's; a 2 eps trigger was measured to
// leave the shallow 2-4 eps corners (hull_impl/README.md).
constexpr double kFoldReflex = 1.5;
// Limits on what a collapse may produce (eps): the coplanar pass's thick-face flatness bound, and a reflex
// corner below the oracles' warning band's upper half.
constexpr double kFoldFlat = 1.75, kFoldReflexKeep = 1.5;
// How far (eps) the collapsed vertex may end above a changed face's plane: eps, the containment
// pass's bound, except for a fold deeper than kFoldDeep eps, where up to kFoldTop is accepted (the
// point is then repartitioned like any orphan, and taken back as an eye if it is outside). A fold
// that deep is a reflex corner no later merge removes; the oracles' containment bound is 2 eps.
// Measured (seed 7, talk/float32 6950): 1.5 for every fold made 2 reflex-corner cases clean but 4
// builds "failed" with a point 2.06-2.45 eps outside; from 64 eps deep, one case (polytope_edges,
// 994 points, a 1250 eps corner) ends clean and one failed build ends ok; talk/float64 3000 unchanged.
constexpr double kFoldTop = 1.5, kFoldDeep = 64;
// Inside a coplanar-pass trial (S.tlog) the bound is the pass's thick-face bound instead
// (coplanar_pass.h kThickOutside): the trial measures the collapsed vertex again as a point its
// faces absorb (settle: at most thick_outside() eps above, on the input where it has it), and
// rolls back beyond that. Seed 7, talk/float32: two nearly coplanar triangles whose union is a
// dart kept their coplanar edge because the dart's corner ended 1.11 eps above (case 1451).
constexpr double kFoldTopTrial = 1.75;
// A corner at most this deep (eps) is within the oracles' warning band: it is collapsed only when
// that leaves no coplanar edge on the changed faces (measured: collapsing them on the same terms
// as deep folds changed later iterations into a face facing inward, fuzz 5436 case 138, capsule).
constexpr double kFoldShallow = 1.75;
// A hidden fold's two faces are merged after the collapse: merge.h's kMergeFlatKeep, the bound
// merge_is_flat holds that merge to.
constexpr double kFoldMergeFlat = 1.5;
// A hidden fold is collapsed only when deeper than this (eps), between faces whose normals are
// within acos(kHiddenFoldCos) (2.6 degrees) of each other.
constexpr double kHiddenFold = 4.0, kHiddenFoldCos = 0.999;
// Largest merged face a hidden fold's collapse judges (vertices; its list is on the stack).
constexpr int32_t kFoldMergeMax = 64;
// Largest vertex degree considered (the candidates' bookkeeping is on the stack).
constexpr int32_t kFoldMaxDegree = 12;

// How far corner V lies inside the line through its neighbours A, B in the plane with unit normal
// nn: -(V-A)x(B-A).n over the longest side of triangle A V B (the convexity oracle's measure,
// oracles/convexity.py corner_reflex_depth); 0 when it turns outward.
inline double corner_reflex(const Vec3<double>& A, const Vec3<double>& V, const Vec3<double>& B, const Vec3<double>& nn) {
  const double turn = dot(cross(V - A, B - A), nn);
  if (!(turn < 0)) return 0;  // only an inward turn needs its depth (the square root)
  const double side = std::sqrt(std::max(length2(V - A), std::max(length2(B - V), length2(B - A))));
  return side > 0 ? -turn / side : 0;
}
// corner_reflex of the corner a loop makes between its edges in -> out (head(in) == tail(out)).
template <class T>
double turn_reflex(const State<T>& S, int32_t in, int32_t out, const Vec3<double>& nn) {
  return corner_reflex(convert<double>(S.p[S.tail(in)]), convert<double>(S.p[S.e_head[in]]),
                       convert<double>(S.p[S.e_head[out]]), nn);
}

// Deepest reflex corner of face f in the plane with unit normal nn (corner_reflex). Returns the
// depth, and in *corner the half-edge whose head is that corner (-1 when no corner turns inward).
template <class T>
double worst_corner(const State<T>& S, int32_t f, Vec3<double> nn, int32_t* corner) {
  double worst = 0;
  if (corner) *corner = -1;
  const int32_t e0 = S.f_edge[f];
  int32_t e = e0, guard = 0;
  do {
    const Vec3<double> A = convert<double>(S.p[S.e_head[S.e_prev[e]]]), V = convert<double>(S.p[S.e_head[e]]),
                       B = convert<double>(S.p[S.e_head[S.e_next[e]]]);
    const double d = corner_reflex(A, V, B, nn);
    if (d > worst) { worst = d; if (corner) *corner = e; }
    e = S.e_next[e];
  } while (e != e0 && ++guard <= S.ecap);
  return worst;
}

// The unit normal of faces f and g merged, as merge_is_flat predicts it: the sum of their Newell
// vectors (shared edges cancel: the vector area is additive), i.e. the area-weighted normal.
// False when it is zero (zero-area slivers).
template <class T>
bool merged_normal(const State<T>& S, int32_t f, int32_t g, Vec3<double>& nn) {
  nn = convert<double>(S.f_n[f]) * double(S.f_area[f]) + convert<double>(S.f_n[g]) * double(S.f_area[g]);
  const double len = length(nn);
  if (!(len > 0)) return false;
  nn = nn * (1.0 / len);
  return true;
}

// The ends of the run of edges face f shares with g = opposite_face(hadj), hadj in the run, as
// merge_adjacent merges it: adj_prev -> run -> adj_next in f, opp_prev -> twins -> opp_next in g.
// The merged loop then turns at two new corners: adj_prev -> opp_next (the run's start) and
// opp_prev -> adj_next (its end). False when a walk does not end (a broken neighbour).
struct RunEnds { int32_t adj_prev, adj_next, opp_prev, opp_next; };
template <class T>
bool shared_run_ends(const State<T>& S, int32_t hadj, RunEnds& r) {
  const int32_t g = S.opposite_face(hadj), hopp = S.e_twin[hadj];
  r = {S.e_prev[hadj], S.e_next[hadj], S.e_prev[hopp], S.e_next[hopp]};
  int32_t guard = 0;
  while (S.opposite_face(r.adj_prev) == g && guard++ < S.ecap) {
    r.adj_prev = S.e_prev[r.adj_prev];
    r.opp_next = S.e_next[r.opp_next];
  }
  while (S.opposite_face(r.adj_next) == g && guard++ < S.ecap) {
    r.opp_prev = S.e_prev[r.opp_prev];
    r.adj_next = S.e_next[r.adj_next];
  }
  return guard < S.ecap;
}

// Plane of a vertex list in double: unit normal (Newell about the centroid; a triangle's
// triangle_normal, as loop_plane) and centroid. False for a zero normal.
template <class T>
bool list_plane(const State<T>& S, const int32_t* vs, int32_t k, Vec3<double>& n, Vec3<double>& c) {
  c = mean_about_list<double>(vs, k, [&](int32_t v) { return convert<double>(S.p[v]); });
  n = {0, 0, 0};
  if (k == 3) {
    n = triangle_normal(convert<double>(S.p[vs[0]]), convert<double>(S.p[vs[1]]), convert<double>(S.p[vs[2]]));
  } else {
    Vec3<double> a = convert<double>(S.p[vs[k - 1]]) - c;
    for (int32_t i = 0; i < k; ++i) {
      const Vec3<double> b = convert<double>(S.p[vs[i]]) - c;
      newell_step(n, a, b);
      a = b;
    }
  }
  const double len = length(n);
  if (!(len > 0)) return false;
  n = n * (1.0 / len);
  return true;
}

// Flatness (max |distance| of a vertex to the plane), height of the highest vertex above it and
// deepest reflex corner of a vertex list.
template <class T>
void list_shape(const State<T>& S, const int32_t* vs, int32_t k, Vec3<double> n, Vec3<double> c, double& flat, double& top, double& reflex) {
  flat = 0;
  top = 0;
  reflex = 0;
  for (int32_t i = 0; i < k; ++i) {
    const Vec3<double> V = convert<double>(S.p[vs[i]]);
    flat = std::max(flat, std::fabs(dot(n, V - c)));
    top = std::max(top, dot(n, V - c));
    if (k <= 3) continue;
    const Vec3<double> A = convert<double>(S.p[vs[(i + k - 1) % k]]), B = convert<double>(S.p[vs[(i + 1) % k]]);
    const double side = std::sqrt(std::max(length2(V - A), std::max(length2(B - V), length2(B - A))));
    if (side > 0) reflex = std::max(reflex, -dot(cross(V - A, B - A), n) / side);
  }
}

// Vector area of a vertex list, twice the area along its normal (list_plane's unnormalised
// normal: Newell sums about the centroid, a triangle's cross product). Additive: the vector area
// of two faces merged along shared edges is the sum of theirs.
template <class T>
Vec3<double> list_area(const State<T>& S, const int32_t* vs, int32_t k) {
  const Vec3<double> c = mean_about_list<double>(vs, k, [&](int32_t v) { return convert<double>(S.p[v]); });
  Vec3<double> n{0, 0, 0}, a = convert<double>(S.p[vs[k - 1]]) - c;
  for (int32_t i = 0; i < k; ++i) {
    const Vec3<double> b = convert<double>(S.p[vs[i]]) - c;
    n = n + cross(a, b);
    a = b;
  }
  return n;
}

// Collapses the corner vertex v = head(ein) of a face into the neighbour that leaves the best
// faces (file comment); true when it did. mf, mg (optional): two faces around v across a
// coplanar edge that is to be merged once v is gone (hidden_fold). v's height and the bend are
// then judged on their merged face, which is what the hull keeps (v can be more than eps above
// either of them alone: 1.3 eps in the fixture talk-float32-folded-vertex-lens), and the edge
// between them is not tested.
template <class T>
bool collapse_fold(State<T>& S, int32_t ein, bool shallow, int32_t mf = -1, int32_t mg = -1, bool deep = false) {
  const int32_t v = S.e_head[ein];
  const double eps = double(S.eps);
  // out-edges of v, in order around it; the faces around v are their faces
  int32_t out[kFoldMaxDegree];
  int32_t deg = 0;
  {
    const int32_t o0 = S.e_next[ein];
    int32_t o = o0;
    do {
      if (deg == kFoldMaxDegree) return false;
      out[deg++] = o;
      o = S.e_next[S.e_twin[o]];
    } while (o != o0);
  }
  if (deg < 3) return false;
  int32_t face[kFoldMaxDegree];
  for (int32_t j = 0; j < deg; ++j) face[j] = S.e_face[out[j]];
  for (int32_t j = 0; j < deg; ++j)
    for (int32_t i = 0; i < j; ++i)
      if (face[i] == face[j]) return false;  // a face visits v twice: not a simple star
  // per changed face: its new vertex list (in S.shared), plane, and its flatness before
  int32_t off[kFoldMaxDegree + 1];
  double old_flat[kFoldMaxDegree];
  Vec3<double> old_n[kFoldMaxDegree];
  for (int32_t j = 0; j < deg; ++j) {
    const int32_t f = face[j], e0 = S.f_edge[f];
    int32_t k = 0, e = e0;
    do { S.shared[k++] = S.e_head[e]; e = S.e_next[e]; } while (e != e0 && k < S.ecap);
    Vec3<double> n, c;
    double r, top;
    if (!list_plane(S, S.shared, k, n, c)) return false;
    list_shape(S, S.shared, k, n, c, old_flat[j], top, r);
    old_n[j] = convert<double>(S.f_n[f]);
  }
  const Vec3<double> pv = convert<double>(S.p[v]);
  int32_t jmf = -1, jmg = -1;
  for (int32_t j = 0; j < deg; ++j) {
    if (face[j] == mf) jmf = j;
    if (face[j] == mg) jmg = j;
  }
  if (jmf < 0 || jmg < 0) jmf = jmg = -1;
  auto paired = [&](int32_t a, int32_t b) { return jmf >= 0 && ((a == mf && b == mg) || (a == mg && b == mf)); };
  int32_t best = -1;
  int32_t best_coplanar = 0;
  double best_flat = 0;
  Vec3<double> cn[kFoldMaxDegree], cc[kFoldMaxDegree];
  // out-degree of a vertex, from one of its out-edges
  auto degree = [&](int32_t x0) {
    int32_t d = 0, x = x0;
    do { ++d; x = S.e_next[S.e_twin[x]]; } while (x != x0 && d <= S.ecap);
    return d;
  };
  for (int32_t cand = 0; cand < deg; ++cand) {
    const int32_t o = out[cand], t = S.e_twin[o], u = S.e_head[o];
    const int32_t P = S.e_face[o], Q = S.e_face[t];
    // A triangle P = (v, u, x) or Q = (u, v, y) would end as a 2-gon: it is deleted and the
    // faces across its two other edges become neighbours (the triangle-mesh edge collapse). Its
    // third vertex then loses a face, so it must keep three; not both at once.
    const bool triP = S.face_size(P) == 3, triQ = S.face_size(Q) == 3;
    if (triP && triQ) continue;
    const int32_t xP = triP ? S.e_head[S.e_next[o]] : -1, yQ = triQ ? S.e_head[S.e_next[t]] : -1;
    if (triP && degree(S.e_twin[S.e_next[o]]) < 4) continue;             // x -> u is an out-edge of x
    if (triQ && degree(S.e_next[S.e_next[t]]) < 4) continue;             // y -> u is an out-edge of y
    // link condition: no other neighbour of v is already a neighbour of u (a doubled edge; the
    // deleted triangle's third vertex is the one allowed), and no face around v other than P, Q
    // has u (it would visit u twice)
    const int32_t st = ++S.stamp;
    {
      int32_t x = t, guard = 0;  // t = u -> v: an out-edge of u; walk u's out-edges
      do { S.v_mark[S.e_head[x]] = st; x = S.e_next[S.e_twin[x]]; } while (x != t && ++guard <= S.ecap);
    }
    bool ok = true;
    for (int32_t j = 0; j < deg && ok; ++j) {
      if (j == cand) continue;
      const int32_t z = S.e_head[out[j]];
      if (S.v_mark[z] == st && z != xP && z != yQ) ok = false;
      const int32_t f = face[j];
      if (f == P || f == Q) continue;
      int32_t e = S.f_edge[f], steps = 0;
      do { if (S.e_head[e] == u) ok = false; e = S.e_next[e]; } while (e != S.f_edge[f] && ++steps <= S.ecap);
      if (steps > S.ecap) { S.set_error("collapse: a face loop does not close"); return false; }
    }
    if (!ok) continue;
    const int32_t gone = triP ? P : triQ ? Q : -1;
    // the face that replaces the deleted triangle as a neighbour: across its edge at u
    const int32_t gone_by = triP ? S.opposite_face(S.e_next[o]) : triQ ? S.opposite_face(S.e_next[S.e_next[t]]) : -1;
    // the new vertex lists and their planes
    off[0] = 0;
    for (int32_t j = 0; j < deg && ok; ++j) {
      const int32_t f = face[j], e0 = S.f_edge[f];
      int32_t k = off[j], e = e0;
      if (f == gone) { off[j + 1] = k; continue; }
      do {
        const int32_t h = S.e_head[e];
        if (h != v) S.shared[k++] = h;
        else if (f != P && f != Q) S.shared[k++] = u;
        e = S.e_next[e];
      } while (e != e0 && k < S.ecap);
      off[j + 1] = k;
      const int32_t m = k - off[j];
      double flat, top, reflex;
      if (!list_plane(S, S.shared + off[j], m, cn[j], cc[j])) { ok = false; break; }
      list_shape(S, S.shared + off[j], m, cn[j], cc[j], flat, top, reflex);
      if (dot(cn[j], old_n[j]) <= 0) ok = false;                                   // flipped
      if (flat > std::max(kFoldFlat * eps, old_flat[j])) ok = false;               // bent
      if (reflex > kFoldReflexKeep * eps) ok = false;                               // still folded
      // v outside the plane through the face's highest corner (output_plane, the containment pass)
      if ((j != jmf && j != jmg) && dot(cn[j], pv - cc[j]) - top > (S.tlog ? kFoldTopTrial : deep ? kFoldTop : 1.0) * eps) ok = false;
    }
    if (ok && jmf >= 0) {
      // the merged face of mf and mg: area-weighted normal (merge_is_flat's), centroid of the
      // distinct vertices; within merge_is_flat's bound so the passes do merge it, v within eps
      // above the plane through its highest corner
      if (face[jmf] == gone || face[jmg] == gone) { ok = false; }
      else {
        Vec3<double> nn = list_area(S, S.shared + off[jmf], off[jmf + 1] - off[jmf]) +
                          list_area(S, S.shared + off[jmg], off[jmg + 1] - off[jmg]);
        const double len = length(nn);
        if (!(len > 0)) ok = false;
        else {
          nn = nn * (1.0 / len);
          const int32_t st2 = ++S.stamp;
          // mean of the distinct vertices, as offsets from the first (newell.h loop_plane)
          const Vec3<double> base = convert<double>(S.p[S.shared[off[jmf]]]);
          Vec3<double> c{0, 0, 0};
          int32_t m = 0;
          for (int32_t j : {jmf, jmg})
            for (int32_t i = off[j]; i < off[j + 1]; ++i)
              if (S.v_mark[S.shared[i]] != st2) { S.v_mark[S.shared[i]] = st2; c = c + (convert<double>(S.p[S.shared[i]]) - base); ++m; }
          c = base + c * (1.0 / double(m));
          // the merged loop: mf's list from the shared run's end round to its start, then mg's
          // list strictly between the run's start and end (one run, or the candidate is dropped)
          const int32_t *La = S.shared + off[jmf], *Lb = S.shared + off[jmg];
          const int32_t na = off[jmf + 1] - off[jmf], nb = off[jmg + 1] - off[jmg];
          auto in_b = [&](int32_t x) { for (int32_t i = 0; i < nb; ++i) if (Lb[i] == x) return i; return int32_t(-1); };
          auto shared_edge = [&](int32_t i) {  // La[i] -> La[i+1] is g's edge La[i+1] -> La[i]
            const int32_t ib = in_b(La[(i + 1) % na]);
            return ib >= 0 && Lb[(ib + 1) % nb] == La[i];
          };
          int32_t starts = 0, ia = -1, ie = -1;
          for (int32_t i = 0; i < na; ++i) {
            const bool sh = shared_edge(i), shp = shared_edge((i + na - 1) % na);
            if (sh && !shp) { ++starts; ia = i; }
            if (!sh && shp) ie = i;
          }
          int32_t mlist[2 * kFoldMergeMax], mk = 0;
          if (starts != 1 || ie < 0 || na + nb > 2 * kFoldMergeMax) ok = false;
          else {
            for (int32_t i = ie;; i = (i + 1) % na) { mlist[mk++] = La[i]; if (i == ia) break; }
            const int32_t ib0 = in_b(La[ia]);
            for (int32_t i = (ib0 + 1) % nb; Lb[i] != La[ie] && mk < 2 * kFoldMergeMax; i = (i + 1) % nb) mlist[mk++] = Lb[i];
            double flat, top, reflex;
            list_shape(S, mlist, mk, nn, c, flat, top, reflex);
            if (flat > kFoldMergeFlat * eps || reflex > kFoldReflexKeep * eps || dot(nn, pv - c) > eps) ok = false;
          }
        }
      }
    }
    if (!ok) continue;
    // the edges of the changed faces: none concave (fat-plane centroid test, both ways)
    int32_t coplanar = 0;
    double worst_flat = 0;
    for (int32_t j = 0; j < deg && ok; ++j) {
      const int32_t f = face[j], e0 = S.f_edge[f];
      if (f == gone) continue;
      int32_t e = e0, steps = 0;
      do {
        if (e != o && e != t && !paired(f, S.opposite_face(e))) {
          int32_t g = S.opposite_face(e);
          if (g == gone) g = gone_by;
          Vec3<double> gn, gc;
          int32_t jg = -1;
          for (int32_t i = 0; i < deg; ++i)
            if (face[i] == g) jg = i;
          if (jg >= 0) { gn = cn[jg]; gc = cc[jg]; }
          else { gn = convert<double>(S.f_n[g]); gc = convert<double>(S.f_c[g]); }
          const double s = std::max(dot(cn[j], gc - cc[j]), dot(gn, cc[j] - gc));
          if (s > eps) { ok = false; break; }
          if (s > -eps) ++coplanar;
        }
        e = S.e_next[e];
      } while (e != e0 && ++steps <= S.ecap);
      if (steps > S.ecap) { S.set_error("collapse: a face loop does not close"); return false; }
      double flat, top, reflex;
      list_shape(S, S.shared + off[j], off[j + 1] - off[j], cn[j], cc[j], flat, top, reflex);
      worst_flat = std::max(worst_flat, flat);
    }
    if (!ok || (shallow && coplanar > 0)) continue;
    if (best < 0 || coplanar < best_coplanar || (coplanar == best_coplanar && worst_flat < best_flat)) {
      best = cand;
      best_coplanar = coplanar;
      best_flat = worst_flat;
    }
  }
  if (best < 0) return false;

  // apply: in-edges of v now end at u; v -> u leaves P, u -> v leaves Q. Every write is
  // journaled (merge.h journal_*): inside a coplanar-pass trial its undo log takes it back.
  const int32_t o = out[best], t = S.e_twin[o], u = S.e_head[o];
  const int32_t P = S.e_face[o], Q = S.e_face[t];
  for (int32_t j = 0; j < deg; ++j) journal_face(S, face[j]);
  for (int32_t j = 0; j < deg; ++j)
    if (out[j] != o) { journal_edge(S, S.e_twin[out[j]]); S.e_head[S.e_twin[out[j]]] = u; }
  int32_t gone = -1;
  for (int32_t x : {o, t}) {
    const int32_t f = S.e_face[x], pp = S.e_prev[x], nn = S.e_next[x];
    journal_edge(S, x);
    journal_edge(S, pp);
    journal_edge(S, nn);
    if (S.e_next[nn] == pp) {
      // a triangle: delete it, its two other edges' twins become twins of each other
      const int32_t a = S.e_twin[pp], b = S.e_twin[nn];
      journal_edge(S, a);
      journal_edge(S, b);
      S.e_twin[a] = b;
      S.e_twin[b] = a;
      S.kill_face(f);
      S.free_edge(pp);
      S.free_edge(nn);
      S.free_edge(x);
      gone = f;
      continue;
    }
    S.e_next[pp] = nn;
    S.e_prev[nn] = pp;
    if (S.f_edge[f] == x) S.f_edge[f] = nn;
    S.free_edge(x);
  }
  (void)P; (void)Q;
  for (int32_t j = 0; j < deg; ++j) {
    if (face[j] == gone) continue;
    compute_plane(S, face[j]);
    S.dump_conflicts(face[j]);  // their planes moved: let their points be repartitioned
    S.add_work(face[j]);
  }
  // v is a point on the hull's surface now; repartitioned once, as a repair's deleted vertex
  if (!S.v_readded[v]) { journal_vertex(S, v, true); S.v_readded[v] = 1; S.push_orphan(v); }
  ++S.count.folds_removed;
  if (jmf >= 0 && !S.error && S.f_alive[mf] && S.f_alive[mg]) {
    // the pair is merged now: its planes were recomputed without v, and the edge between them
    // may have turned convex by the centroid test, which would leave v above one of them (it was
    // then re-inserted, folded again and collapsed again, up to ten times in fuzz 5986)
    const int32_t e0 = S.f_edge[mf];
    int32_t e = e0, steps = 0, shared = -1;
    do { if (S.opposite_face(e) == mg) { shared = e; break; } e = S.e_next[e]; } while (e != e0 && ++steps <= S.ecap);
    if (shared >= 0) merge_adjacent(S, mf, shared);
  }
  return !S.error;
}

// A fold not merged yet: face f and its neighbour g across a coplanar edge run (the fat-plane
// centroid test calls it non-convex but not concave) whose merge would leave one end of the run
// as a corner more than `lim` inside the line through its new neighbours. merge_one undoes such a
// merge (kReflexMerge), so the edge stays coplanar; the widened horizon (horizon.h) makes these
// where the fold used to be made and merged (fixture talk-float32-folded-vertex-lens: the eye's
// cone covers the old face, and the eye's neighbour across the new coplanar edge lies 3e4 eps
// inside the merged outline, 1.3 eps off the merged plane). The corner is judged in the merged
// face's plane, the area-weighted normal merge_is_flat uses. Returns the in-edge of f whose head
// is the deepest such corner, or -1; *depth its depth.
template <class T>
int32_t hidden_fold(const State<T>& S, int32_t f, double lim, double* depth, int32_t* partner) {
  const T eps = S.eps;
  const int32_t e0 = S.f_edge[f];
  int32_t e = e0, guard = 0, found = -1;
  double worst = lim;
  *partner = -1;
  do {
    const int32_t g = S.opposite_face(e);
    // run starts only: the previous edge borders another face
    if (g != f && S.opposite_face(S.e_prev[e]) != g && S.f_alive[g]) {
      const bool nonconvex = S.dist_point(f, S.f_c[g]) > -eps || S.dist_point(g, S.f_c[f]) > -eps;
      const bool concave = S.dist_point(f, S.f_c[g]) > eps || S.dist_point(g, S.f_c[f]) > eps;
      if (nonconvex && !concave && dot(convert<double>(S.f_n[f]), convert<double>(S.f_n[g])) > kHiddenFoldCos) {
        RunEnds r;
        Vec3<double> nn;
        if (shared_run_ends(S, e, r) && merged_normal(S, f, g, nn)) {
          // the merged loop's two new corners, each with the in-edge of f whose head it is: the
          // run's start a = tail(e) (f's edge into a), its end b (the run's last edge of f)
          const int32_t corners[2][3] = {{r.adj_prev, r.opp_next, r.adj_prev}, {r.opp_prev, r.adj_next, S.e_prev[r.adj_next]}};
          for (const auto& c : corners) {
            const double d = turn_reflex(S, c[0], c[1], nn);
            if (d > worst) { worst = d; found = c[2]; *partner = g; }
          }
        }
      }
    }
    e = S.e_next[e];
  } while (e != e0 && ++guard <= S.ecap);
  if (depth) *depth = worst;
  return found;
}

// Removes the folded vertices of the work list's faces (file comment); true when it removed any.
// `merges0`: S.count.merges when the caller's merging began; a fold needs a merge, so an iteration
// without one costs nothing here.
template <class T>
bool remove_folds(State<T>& S, int64_t merges0) {
  if (S.exact || !S.safety_nets || S.mutant || S.j_on || S.count.merges == merges0) return false;
  const double lim = kFoldReflex * double(S.eps);
  bool any = false;
  for (int32_t k = 0; k < S.nwork && !S.error; ++k) {  // nwork grows with the faces a collapse touches
    const int32_t f = S.work[k];
    if (!S.f_alive[f]) continue;
    // a face keeps folds while each collapse helps; every collapse removes a vertex, so this ends
    for (int32_t guard = 0; guard < 8 && S.f_alive[f]; ++guard) {
      const int32_t e0 = S.f_edge[f];
      if (S.e_next[S.e_next[S.e_next[e0]]] == e0) break;  // a triangle has no reflex corner
      int32_t corner;
      const double depth = worst_corner(S, f, convert<double>(S.f_n[f]), &corner);
      if (!(depth > lim) || corner < 0) break;
      if (!collapse_fold(S, corner, depth <= kFoldShallow * double(S.eps), -1, -1, depth > kFoldDeep * double(S.eps))) break;
      any = true;
    }
    // then the folds a coplanar edge of f hides (hidden_fold)
    for (int32_t guard = 0; guard < 8 && S.f_alive[f] && !S.error; ++guard) {
      double depth;
      int32_t partner;
      const int32_t corner = hidden_fold(S, f, kHiddenFold * double(S.eps), &depth, &partner);
      if (corner < 0 || !collapse_fold(S, corner, depth <= kFoldShallow * double(S.eps), f, partner)) break;
      any = true;
    }
  }
  return any;
}

}  // namespace qh
