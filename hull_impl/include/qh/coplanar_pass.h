// Final pass over the coplanar edges the main loop leaves behind ("the fat-plane gray zone").
//
// Why they exist: merge.h's merge_is_flat refuses a coplanar merge that would bend the merged face
// more than 1.5 eps or let a repair delete a vertex more than eps above it (a safety net beyond
// the talk, for containment). The typical case is an eye h = 1-4 eps above an old face: its fan
// triangles have centroids ~h/3 above the old plane, so the talk's centroid test calls their
// edges coplanar, but merging the fan back deletes the eye while it sticks out. Refusing keeps
// the hull contained but leaves edges the talk's invariant forbids (both centroids within eps of
// the other plane), which the strict convexity oracle reports.
//
// The resolution is Qhull's "thick facet" (Barber et al. 1996 §4; geom2_r.c qh_check_maxout):
// merge anyway when the merged face can absorb the points it covers within a bounded thickness.
// In our terms a merge is accepted when, measured in double on the hull that results (not a
// prediction), every face it touched
//   - is planar within kThickPlanar eps of its Newell plane (the oracles' bound is 2 eps;
//     thick_planar(), flat_enough: higher where the oracles' own measure is taken),
//   - keeps every point it deleted or that is now outside it within thick_outside() eps of its
//     supporting plane (kThickOutside on the working coordinates; on the input and against the
//     reported planes kThickOutsideInput, or the float64 thick64(); see height_of; the oracles'
//     bound is 2 eps), and
//   - is a convex polygon (no corner reflex by more than kReflexGuard eps in min_turn's measure,
//     unless the oracle's own measure, max_reflex, keeps it within kReflexAccept eps), and
//   - leaves fewer coplanar edges around it than before, no edge near concave and every touched
//     face facing outward.
// Such points are the facet's "outside" points, as Qhull's maxoutside: they stay non-vertices and
// the final containment pass does not re-insert them while they are within thick_outside() eps
// (it still fails the build for anything more than 2 eps out).
//
// Each edge is tried both ways (g into f, then f into g: a different repair chain). An edge no
// merge across it resolves -- typical of a gently curved cap, where merging the two faces
// deletes a vertex 2-3 eps above the merged plane -- is then resolved by merging f or g with
// another nearly coplanar neighbour (run_neighbours: the merged face's centre moves off the edge),
// then by re-partitioning the patch: f, g and a third face merged in one trial (run_groups), a
// bent polygon of the edge cut along a diagonal (run_splits), or the polygon at an end vertex
// cut from that vertex before f and g merge (run_split_merges). With float32 working coordinates
// flatness and the edge measures are taken on the unrounded input, as the oracles take them
// (fine_input, kThickPlanarInput).
// A trial's merge may leave a seam corner folded: two nearly coplanar triangles whose union is a
// dart (a corner 2.7-6.7 eps inside the line through its neighbours, fuzz seed 7 talk/float32).
// The trial then collapses that corner as the main loop would (vertex_removal.h remove_folds)
// before it is judged; measured on talk/float32 6950, error cases 28 -> 24 and failed 12 -> 11,
// on talk/float64 3000 error cases 15 -> 13, no case worse.
// Points are measured against the plane the oracles fit (support_plane: Newell, or least squares
// when flatter, through the highest corner).
// Left with coplanar edges, a hull whose input lies within kThinVerdict eps of a point, a line or
// a plane is degenerate input of that dimension (thin_point_or_line, flat_hull).
//
// A merge is tried on the real state and rolled back when it fails these tests: the merge and its
// repairs change faces beyond the two merged ones, and predicting that outcome is what let the
// in-loop test be wrong. The rollback replays an undo log of what the trial wrote (TrialUndo),
// so a trial costs what it touches; trials are bounded (kMaxTrials per pass, and each phase by
// its own budget), so the pass always ends (a kept split adds a face, so face counts do not
// bound it).
#pragma once
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <cstring>
#include <utility>
#include <vector>

#include "classify.h"
#include "merge.h"
#include "mesh.h"
#include "newell.h"
#include "validate.h"

namespace qh {

// Bounds of a thick face, in eps (the oracles judge at k = 2; the margin covers their
// recomputation of planes in double from the unrounded input).
constexpr double kThickPlanar = 1.75;
constexpr double kThickOutside = 1.75;
// With the unrounded input at hand (CoplanarPass::set_input), a merged face's flatness is
// (float32 only: see CoplanarPass::fine_input)
// measured as the planarity oracle measures it -- its plane fitted to the input coordinates
// (Newell about the centroid, least squares when flatter) -- so the margin kThickPlanar keeps for
// the rounding of the working coordinates (float32: up to ~0.3 eps per point along a normal) is
// not needed there: the face must be within kThickPlanarInput eps on the input and within
// kThickPlanarWork eps on the working coordinates (validate()'s final check, kPlanarFinal = 2,
// measures those). Fuzz, talk/float32: a pairwise merge bent 1.76-1.98 eps, which the oracles
// accept, was the only thing between ~15 hulls and a clean result.
constexpr double kThickPlanarInput = 1.96;
constexpr double kThickPlanarWork = 1.98;
// With the input at hand (fine_input), a point a thick face absorbs is measured as the
// containment oracle measures it (the input point against the input-fitted supporting plane) and
// as the final containment pass does (against the output planes); both must be within this many
// eps, and the containment pass then leaves it as it is (Quickhull::containment_pass). The
// oracle and the final check are at 2 eps; the two measures here are theirs up to a few ulps.
// Fuzz, talk/float32: trials rejected for a point 1.75-1.95 eps out on the rounded coordinates
// were the most frequent near miss on the hulls left with coplanar edges.
constexpr double kThickOutsideInput = 1.9;
// Double working coordinates (CoplanarPass::fine_double): the oracles measure the working
// coordinates themselves, but round by ~0.2 eps on their own (and a needle's least-squares
// normal is not accurate to eps), so the float32 bounds near 2 eps do not hold there.
// Their rounding is a fraction of an ulp of the largest coordinate per evaluation, so the
// margin below 2 eps is kRound64 such ulps (DBL_EPSILON times the largest coordinate), bounded
// to [kThickPlanar, kThick64]: eps 3.3 ulps gets 1.75 eps (fuzz, talk/float64: a fan face kept
// at 1.8 eps by our fit measured 2.005 eps in the planarity oracle's), eps 9 ulps 1.86.
constexpr double kRound64 = 1.25;
constexpr double kThick64 = 1.9;
// ... where eps is at most this many float ulps of the largest coordinate (CoplanarPass::fine_input).
constexpr double kFineEps = 32;

// The input coordinates, rescaled like the working ones (State::p) but not rounded to T.
struct InputPoints {
  const double* x = nullptr;
  double k = 0;  // 2^-ex when a normal double (the product is exact), else 0: ldexp
  int ex = 0;
  explicit operator bool() const { return x != nullptr; }
  Vec3<double> operator()(int32_t i) const {
    const double* q = x + 3 * size_t(i);
    if (k > 0) return {q[0] * k, q[1] * k, q[2] * k};
    return {std::ldexp(q[0], -ex), std::ldexp(q[1], -ex), std::ldexp(q[2], -ex)};
  }
};

// Face f's plane as the oracles fit it (oracles/geometry.py face_planes + refit_bent_faces), on
// the points at(v): a triangle's normal from the cross product of its two shortest sides (the
// oracles round it exactly; this is within a few ulps for any triangle that is not a sliver),
// a polygon's Newell normal about its centroid, replaced by the least-squares one when the
// polygon is bent more than eps off it and that one is flatter. Unit normal n, centroid c; false
// for a zero-area face. (newell.h double_plane is the same on the working coordinates.)
template <class T, class At>
bool fit_plane(const State<T>& S, int32_t f, double eps, const At& at, Vec3<double>& n, Vec3<double>& c) {
  const int32_t e0 = S.f_edge[f];
  int32_t k = 0, e = e0;
  c = mean_about<double>(S, f, k, at);  // newell.h: accurate far off the origin
  if (k < 3 || k > S.ecap) return false;
  if (k == 3) {
    n = triangle_normal(at(S.e_head[e0]), at(S.e_head[S.e_next[e0]]), at(S.e_head[S.e_prev[e0]]));
  } else {
    n = {0, 0, 0};
    Vec3<double> a = at(S.e_head[S.e_prev[e0]]) - c;
    e = e0;
    do { const Vec3<double> b = at(S.e_head[e]) - c; newell_step(n, a, b); a = b; e = S.e_next[e]; } while (e != e0);
  }
  const double l = length(n);
  if (!(l > 0)) return false;
  n = n * (1.0 / l);
  if (k > 3) refit_bent(n, c, eps, [&](auto fn) { int32_t x = e0; do { fn(at(S.e_head[x])); x = S.e_next[x]; } while (x != e0); });
  return true;
}

// Largest distance of face f's corners from its fit_plane on the points at(v) (the planarity
// oracle's measure); 0 for triangles and zero-area faces.
template <class T, class At>
double planar_deviation(const State<T>& S, int32_t f, double eps, const At& at) {
  Vec3<double> n, c;
  const int32_t e0 = S.f_edge[f];
  int32_t k = 0, x = e0;
  do { ++k; x = S.e_next[x]; } while (x != e0 && k <= S.ecap);
  if (k <= 3 || !fit_plane(S, f, eps, at, n, c)) return 0;
  double dev = 0;
  do { dev = std::max(dev, std::fabs(dot(n, at(S.e_head[x]) - c))); x = S.e_next[x]; } while (x != e0);
  return dev;
}
// Deepest reflex corner of face f as the convexity oracle measures it (oracles/convexity.py
// corner_reflex_depth, vertex_removal.h corner_reflex) in the plane fit_plane gives on the points
// at(v) (the oracle's plane: Newell, least squares when flatter); in *corner the vertex (-1 when
// none turns inward); 0 for triangles and zero-area faces. Merges refuse reflex corners in their
// working Newell plane (merge.h kReflexMerge), but a mandatory merge, the input's rounding, or the
// least-squares plane of a face bent 1-2 eps can still leave one past the oracle's 2 eps: a
// twisted quad 2.6 eps bent on a float32 cylinder 4 eps across (fuzz seed 7, case 5362) is 4.0
// eps reflex in its least-squares plane.
template <class T, class At>
double fitted_reflex(const State<T>& S, int32_t f, double eps, const At& at, int32_t* corner) {
  if (corner) *corner = -1;
  const int32_t e0 = S.f_edge[f];
  int32_t k = 0, x = e0;
  do { ++k; x = S.e_next[x]; } while (x != e0 && k <= S.ecap);
  Vec3<double> n, c;
  if (k <= 3 || k > S.ecap || !fit_plane(S, f, eps, at, n, c)) return 0;
  double worst = 0;
  Vec3<double> A = at(S.e_head[S.e_prev[e0]]), V = at(S.e_head[e0]);
  x = e0;
  do {
    const int32_t nx = S.e_next[x];
    const Vec3<double> B = at(S.e_head[nx]);
    const double d = corner_reflex(A, V, B, n);
    if (d > worst) { worst = d; if (corner) *corner = S.e_head[x]; }
    A = V; V = B; x = nx;
  } while (x != e0);
  return worst;
}
// fitted_reflex on the unrounded input when ip holds it, else on the working points.
template <class T>
double input_reflex(const State<T>& S, int32_t f, const InputPoints& ip, int32_t* corner) {
  const double eps = double(S.eps);
  if (ip) return fitted_reflex(S, f, eps, ip, corner);
  return fitted_reflex(S, f, eps, [&](int32_t v) { return convert<double>(S.p[v]); }, corner);
}

// An edge is a candidate when its worse centroid lies above -kCoplanarBand eps of the other
// face's double Newell plane (the strict oracle's error band is -eps/2; wider for the oracle's
// own rounding). An accepted trial must leave no touched edge above +kConcaveGuard eps.
constexpr double kCoplanarBand = 0.75;
constexpr double kConcaveGuard = 0.9;
// The strict convexity oracle's error band (centre above -eps/2), with a margin; see count_edges.
constexpr double kStrictBand = 0.55;
constexpr double kStrictBandInput = 0.52;
constexpr int32_t kStrictWeight = 1 << 16;
// ... and no touched polygon with a corner reflex by more than this (see min_turn).
constexpr double kReflexGuard = 1.0;
// ... unless its deepest reflex corner, in the convexity oracle's own measure (merge.h
// max_reflex: depth over the longest side of the corner's triangle; the oracle errs beyond 2 eps)
// stays within this: min_turn divides by the two sides' sum and calls a corner of a long thin
// merged cap reflex by 1.7 eps whose depth is a fraction of an eps (fuzz: lens, triangle_fan).
constexpr double kReflexAccept = 1.5;
// The final check's reflex bound (eps, fitted_reflex on the input): the convexity oracle errs past 2.
constexpr double kReflexFinal = 2.0;
constexpr int kMaxTrials = 256;
// Neighbours tried for an edge no merge across it resolves (run_neighbours).
constexpr double kNeighbourBand = 3.0;
constexpr int kNeighbourTries = 4;
// ... and at most this many of their trials per pass (the pass runs after every main loop, and
// hulls that end `failed` after many containment rounds would pay it each time).
constexpr int kNeighbourTrials = 48;
// Group trials (run_groups): third faces per coplanar edge, trials per pass.
constexpr int kGroupTries = 4;
constexpr int kGroupTrials = 48;
// Split trials (run_splits): diagonals per polygon, trials per pass.
constexpr int kSplitTries = 12;
constexpr int kSplitTrials = 64;
// run_bent: trials per call (a face of m corners has m(m-3)/2 diagonals).
constexpr int kBentTrials = 256;
// Rollback of one trial: the trial log (mesh.h TrialLog) holds every edge and face record the
// merge and its repairs wrote, in order, each as it was before the write (the hooks are the
// main loop's own journal_* calls, so nothing a merge writes escapes them), plus the faces the
// repartition wrote to (every face on the work list before resolve_orphans). Undo replays it
// backwards, so each slot ends with its oldest record: its state before the trial. A trial costs
// what it touches, not the hull's size (the whole-state copy it replaces made the pass too dear
// to run beyond ~30k vertices: a 1e5-point sphere kept its coplanar edges).
// What the log does not hold, and why that is enough:
// - the free lists: a merge only releases slots, so the saved stack tops restore them (a split
//   allocates from the bump pointers only, which are saved too);
// - the conflict segments: resolve_orphans only appends (old records stay where they were)
//   unless it compacts, which begin() rules out by leaving room for every live record;
// - the eye heap: empty when the main loop ends, so its saved size restores it;
// - stamps and marks (f_work, f_visit, v_mark, f_ver): monotonic, never restored;
// - orphans and the work list: scratch of the trial.
template <class T>
class TrialUndo {
 public:
  void begin(State<T>& S) {
    // room for every live record (<= n) without compacting, which would move every segment
    if (S.segbump + int64_t(S.n) + 64 > S.segcap) S.compact_segments();
    log_.edges.clear();
    log_.faces.clear();
    log_.verts.clear();
    etop_ = S.efree.top;
    ftop_ = S.ffree.top;
    ebump_ = S.efree.bump;
    fbump_ = S.ffree.bump;
    segbump_ = S.segbump;
    seglimit_ = S.seglimit;
    nheap_ = S.nheap;
    count_ = S.count;
    S.seglimit = S.segcap;
    S.tlog = &log_;
  }
  // The faces resolve_orphans may write to: call right before it.
  void log_work(State<T>& S) {
    for (int32_t k = 0; k < S.nwork; ++k) S.tlog_face(S.work[k]);
  }
  void keep(State<T>& S) {
    S.tlog = nullptr;
    S.seglimit = seglimit_;
  }
  void undo(State<T>& S) {
    S.tlog = nullptr;
    for (size_t k = log_.edges.size(); k-- > 0;) {
      const auto& r = log_.edges[k];
      S.e_twin[r.e] = r.twin; S.e_next[r.e] = r.next; S.e_prev[r.e] = r.prev; S.e_face[r.e] = r.face; S.e_head[r.e] = r.head; S.e_alive[r.e] = r.alive;
    }
    for (size_t k = log_.faces.size(); k-- > 0;) {
      const auto& r = log_.faces[k];
      S.f_edge[r.f] = r.edge;
      for (int q = 0; q < 3; ++q) S.f_tri[3 * size_t(r.f) + q] = r.tri[q];
      S.f_seg[r.f] = r.seg; S.f_cnt[r.f] = r.cnt; S.f_far[r.f] = r.far; S.f_fardist[r.f] = r.fardist;
      S.f_n[r.f] = r.n; S.f_c[r.f] = r.c; S.f_area[r.f] = r.area; S.f_alive[r.f] = r.alive;
    }
    for (size_t k = log_.verts.size(); k-- > 0;) S.v_readded[log_.verts[k].first] = log_.verts[k].second;
    S.efree.top = etop_;
    S.ffree.top = ftop_;
    // a split takes its new slots from the bump pointers only (never the free stacks, whose
    // entries a later release in the same trial would overwrite), so restoring them frees those
    S.efree.bump = ebump_;
    S.ffree.bump = fbump_;
    S.segbump = segbump_;
    S.seglimit = seglimit_;
    S.nheap = nheap_;
    S.count = count_;
    S.norph = 0;
    S.nwork = 0;
    S.error = nullptr;
  }

 private:
  typename State<T>::TrialLog log_;
  int32_t etop_ = 0, ftop_ = 0, ebump_ = 0, fbump_ = 0, nheap_ = 0;
  int64_t segbump_ = 0, seglimit_ = 0;
  Counters count_;
};

// max(n_f . (c_g - c_f), n_g . (c_f - c_g)) for the edge between f and g: the strict convexity
// oracle's measure (its planes are those of double_plane, through the centroids).
template <class T>
bool edge_measure(const State<T>& S, int32_t f, int32_t g, double& s) {
  Vec3<double> nf, cf, ng, cg;
  if (!double_plane(S, f, nf, cf) || !double_plane(S, g, ng, cg)) return false;
  s = std::max(dot(nf, cg - cf), dot(ng, cf - cg));
  return true;
}

// Thin-hull verdict, only asked when coplanar edges remain after the pass (a proper hull pays
// nothing). A hull whose every input point lies within kThinVerdict eps of one point, one line or
// one plane is degenerate input of that dimension (the talk's "all points coincident / collinear /
// coplanar within epsilon"): initial.h judges that from its first extreme points only (a point
// pair, the farthest point from their line, from their plane), so a blob a couple of eps across
// passes as 3-D, and no merge can fix its hull -- every edge of a tetrahedron 2 eps wide is
// coplanar (fuzz, talk/float32: 15 of 132 error cases were such 4-vertex hulls of clusters 2-9 eps
// long). The bound is the thick faces' (kThickPlanar; Qhull's maxoutside): a thick face may hold
// points that far off its plane, so input that thin in some dimension is that flat in the same
// sense; the degenerate_status oracle refutes a verdict only beyond 2 eps (for a plane: half
// the width), which leaves room for the rounding of the working coordinates.
constexpr double kThinVerdict = 1.5;
constexpr double kFlatFace = 1.75;

// Largest distance of the input points from the line (a, u), u a unit vector; the points'
// extremes along it in lo_i, hi_i.
template <class T>
double line_deviation(const State<T>& S, Vec3<double> a, Vec3<double> u, int32_t& lo_i, int32_t& hi_i) {
  double dev = 0, lo = INFINITY, hi = -INFINITY;
  for (int32_t i = 0; i < S.n; ++i) {
    const Vec3<double> r = convert<double>(S.p[i]) - a;
    const double t = dot(r, u);
    dev = std::max(dev, length(r - u * t));
    if (t < lo) { lo = t; lo_i = i; }
    if (t > hi) { hi = t; hi_i = i; }
  }
  return dev;
}

// The distinct vertices of the hull (marks: v_mark).
template <class T>
void hull_vertices(State<T>& S, std::vector<int32_t>& verts) {
  const int32_t st = ++S.stamp;
  verts.clear();
  for (int32_t e = 0; e < S.efree.bump; ++e)
    if (S.e_alive[e] && S.v_mark[S.e_head[e]] != st) { S.v_mark[S.e_head[e]] = st; verts.push_back(S.e_head[e]); }
}

// Dimension 0 or 1 of thin input (see kThinVerdict), -1 when it is not that thin: ids = the
// point nearest the bounding box centre (0), the two extremes along the principal line (1).
template <class T>
int thin_point_or_line(State<T>& S, std::vector<int32_t>& ids) {
  const double bound = kThinVerdict * double(S.eps);
  Vec3<double> lo = convert<double>(S.p[0]), hi = lo;
  for (int32_t i = 1; i < S.n; ++i) {
    const Vec3<double> q = convert<double>(S.p[i]);
    lo = {std::min(lo.x, q.x), std::min(lo.y, q.y), std::min(lo.z, q.z)};
    hi = {std::max(hi.x, q.x), std::max(hi.y, q.y), std::max(hi.z, q.z)};
  }
  const Vec3<double> mid = (lo + hi) * 0.5;
  double far = 0, near = INFINITY;
  int32_t best = 0;
  for (int32_t i = 0; i < S.n; ++i) {
    const double d = length(convert<double>(S.p[i]) - mid);
    far = std::max(far, d);
    if (d < near) { near = d; best = i; }
  }
  if (far <= bound) { ids = {best}; return 0; }
  // principal line through the centroid of the hull vertices (as the degenerate_status oracle
  // fits it to the exact hull's; interior points would pull it off a fan's axis)
  std::vector<int32_t> verts;
  hull_vertices(S, verts);
  if (verts.empty()) return -1;
  Scatter sc = scatter_of(int64_t(verts.size()), [&](int64_t k) { return convert<double>(S.p[verts[size_t(k)]]); });
  const Vec3<double> c0 = sc.c;
  Vec3<double> u = largest_eigenvector(sc.a);
  const double l = length(u);
  if (!(l > 0)) return -1;
  u = u * (1.0 / l);
  int32_t i0 = 0, i1 = 0;
  if (line_deviation(S, c0, u, i0, i1) <= bound && i0 != i1) { ids = {std::min(i0, i1), std::max(i0, i1)}; return 1; }
  return -1;
}

// Dimension 2 of thin input: every input point within kThinVerdict eps of one plane. Tried with
// the least-squares normal of the hull vertices (a slab's mid-plane) and the normals of the 16
// largest faces (a slab's two sides), as the degenerate_status oracle measures thickness; gives
// the mid-plane (a, n).
template <class T>
bool flat_hull(State<T>& S, Vec3<double>& a, Vec3<double>& n) {
  std::vector<std::pair<double, int32_t>> big;
  for (int32_t f = 0; f < S.ffree.bump; ++f)
    if (S.f_alive[f]) big.emplace_back(-double(S.f_area[f]), f);
  const size_t m = std::min<size_t>(big.size(), 16);
  std::partial_sort(big.begin(), big.begin() + m, big.end());
  std::vector<int32_t> verts;
  hull_vertices(S, verts);
  if (verts.empty()) return false;
  // the least-squares normal of the vertices first (a slab's mid-plane), then the big faces'
  Scatter sc = scatter_of(int64_t(verts.size()), [&](int64_t k) { return convert<double>(S.p[verts[size_t(k)]]); });
  const Vec3<double> c0 = sc.c;
  const Vec3<double> lsq = smallest_eigenvector(sc.a);
  for (size_t k = 0; k <= m; ++k) {
    // The slab of the vertices' least-squares normal may be 2 kThinVerdict eps wide; along a big
    // face's normal only kFlatFace eps: a cone a few eps wide (a ring and its apex) lies within
    // 1.5 eps of a plane through its axis, but the oracle, searching the normals near the
    // axis of least spread (here the apex's), measures it 6 eps thick.
    const double width = (k == 0 ? 2 * kThinVerdict : kFlatFace) * double(S.eps);
    Vec3<double> nn = lsq, c = c0;
    if (k > 0 && !double_plane(S, big[k - 1].second, nn, c)) continue;
    double lo = INFINITY, hi = -INFINITY;
    for (int32_t v : verts) {
      const double d = dot(nn, convert<double>(S.p[v]) - c);
      lo = std::min(lo, d);
      hi = std::max(hi, d);
    }
    if (!(hi - lo <= width)) continue;
    // The verdict is about the input, not the hull: every input point (up to 2 eps outside the
    // hull) must lie in the slab.
    for (int32_t i = 0; i < S.n; ++i) {
      const double d = dot(nn, convert<double>(S.p[i]) - c);
      lo = std::min(lo, d);
      hi = std::max(hi, d);
    }
    if (hi - lo <= width) {
      n = nn;
      a = c + nn * (0.5 * (lo + hi));
      return true;
    }
  }
  return false;
}

template <class T>
class CoplanarPass {
 public:
  // absorbed / absorbed_ids: the points thick faces absorbed so far (outside their planes by at
  // most kThickOutside eps; flags per input point, empty until the first, and their list). They
  // persist across passes: every later trial must keep them within the bound too, and the final
  // containment pass leaves them where they are.
  CoplanarPass(State<T>& s, std::vector<uint8_t>& absorbed, std::vector<int32_t>& absorbed_ids)
      : S(s), absorbed_(absorbed), ids_(absorbed_ids) {}

  // True when run() ran (the hull was small enough) and left coplanar edges.
  bool left() {
    if (!ran_) return false;
    if (!fresh_) collect_candidates();
    return !cand_.empty();
  }

  // The unrounded input (Quickhull::input_point's data): flatness is then judged on it (see
  // kThickPlanarInput). Without it the pass keeps kThickPlanar on the working coordinates.
  void set_input(InputPoints in) { in_ = in; }

  // Face f's plane for the edge measures: the oracles' fit on the input when it is at hand
  // (fit_plane), else on the working coordinates (double_plane).
  bool plane_of(int32_t f, Vec3<double>& n, Vec3<double>& c) const {
    return fine_input() ? fit_plane(S, f, double(S.eps), in_, n, c) : double_plane(S, f, n, c);
  }
  // plane_of once per face and scan: a scan (new_scan) is a loop over edges that does not change
  // the mesh, so each plane it asks for again is the same. A big polygon's fit (with its
  // least-squares refit when bent) is O(corners), and every edge of it and of its neighbours
  // asked for it anew (fuzz seed 8, talk/float64, case 19212: a 483-point cone_disk took 25 s,
  // 97% of it refitting the disk's plane).
  void new_scan() {
    const size_t F = size_t(S.ffree.bump);
    if (cstamp_.size() < F) { cstamp_.resize(F, 0); cn_.resize(F); cc_.resize(F); cok_.resize(F); }
    ++ccall_;
  }
  bool scan_plane(int32_t x) {
    const size_t i = size_t(x);
    if (cstamp_[i] != ccall_) {
      cstamp_[i] = ccall_;
      cok_[i] = plane_of(x, cn_[i], cc_[i]) ? 1 : 0;
    }
    return cok_[i] == 1;
  }
  // The strict convexity oracle's measure of the edge f-g (see edge_measure) on plane_of's
  // planes, within the current scan.
  bool measure(int32_t f, int32_t g, double& s) {
    if (!scan_plane(f) || !scan_plane(g)) return false;
    const size_t a = size_t(f), b = size_t(g);
    s = std::max(dot(cn_[a], cc_[b] - cc_[a]), dot(cn_[b], cc_[a] - cc_[b]));
    return true;
  }
  // The strict band count_edges weighs: kStrictBand on the working coordinates, kStrictBandInput
  // when measured on the input (then only the small difference between our fit and the oracle's
  // own rounding separates the two).
  double strict_band() const { return fine_input() ? kStrictBandInput : kStrictBand; }
  // The input is at hand and the working precision is float: only then are the oracles' own
  // measures (double, on the input) fine against eps. With double working coordinates eps is a
  // few DBL_EPSILON of the coordinates, the oracles evaluate n . v - d on coordinates of that
  // size (a fuzz case 65686 units from the origin: ~0.2 eps of rounding) and a needle polygon's
  // least-squares normal from a scatter matrix (newell.h refit_bent) is not accurate to eps:
  // with the bounds near 2 eps, talk/float64 got three faces the planarity oracle measured at
  // 2.01-2.17 eps. There the working coordinates are the input anyway, and the margins stay.
  // And only where that rounding is a sizeable part of eps (eps within kFineEps float ulps of
  // the largest coordinate: the talk's and Qhull's formulas, 3-9 ulps): with a merge radius far
  // above it (`absolute` 0.02 on a unit sphere) there is nothing to win from the input, and a
  // face kept bent near 2 eps leaves later merges no room (a 2000-point sphere then failed, a
  // face 6.4 eps bent in a later iteration).
  bool fine_input() const {
    if (!in_ || sizeof(T) != 4) return false;
    return fine_eps(std::numeric_limits<float>::epsilon());
  }
  // Double working coordinates with eps within kFineEps double ulps of the largest coordinate
  // (the talk's and Qhull's formulas): the oracles measure these very coordinates, with their own
  // rounding of ~0.2 eps (see fine_input), so the bounds go up to thick64() (kRound64) --
  // not to the float32 ones near 2 eps.
  bool fine_double() const { return sizeof(T) == 8 && fine_eps(std::numeric_limits<double>::epsilon()); }
  bool fine_eps(double ulp) const {
    if (coord_max_ < 0) {
      double m = 0;
      for (int32_t i = 0; i < S.n; ++i)
        m = std::max(m, std::max(std::fabs(double(S.p[i].x)), std::max(std::fabs(double(S.p[i].y)), std::fabs(double(S.p[i].z)))));
      coord_max_ = m;
    }
    return double(S.eps) <= kFineEps * coord_max_ * ulp;
  }
  mutable double coord_max_ = -1;  // fine_input: max |coordinate| of the working points

  // How far above a face, in eps, a thick face may hold a point (see height_of): the final
  // containment pass leaves absorbed points that are within it where they are.
  double thick_outside() const { return fine_input() ? kThickOutsideInput : fine_double() ? thick64() : kThickOutside; }
  // Flatness bound on the working coordinates (without fine_input).
  double thick_planar() const { return fine_double() ? thick64() : kThickPlanar; }
  // The float64 bound of both (see kRound64).
  double thick64() const {
    (void)fine_double();  // sets coord_max_
    const double ulps = double(S.eps) / (coord_max_ * std::numeric_limits<double>::epsilon());
    return std::max(kThickPlanar, std::min(kThick64, 2.0 - kRound64 / ulps));
  }

  // Runs the pass; returns the number of merges accepted.
  int run() {
    if (S.exact || !S.safety_nets || S.error) return 0;
    ran_ = true;
    int accepted = 0;
    for (int round = 0; round < 8 && within_budget(); ++round) {
      collect_candidates();
      if (cand_.empty()) break;
      int here = 0;
      for (const auto& c : cand_) {
        if (!within_budget()) break;
        const int32_t e = c.second;
        // earlier trials of this round may have changed or freed the edge
        if (!S.e_alive[e] || !S.f_alive[S.e_face[e]]) continue;
        const int32_t f = S.e_face[e], g = S.opposite_face(e);
        double s;
        new_scan();  // the trials before this one changed the mesh
        if (f == g || !measure(f, g, s) || s < -kCoplanarBand * double(S.eps)) continue;
        // Either face may absorb the other: merge_adjacent keeps the first one's loop start and
        // its repairs walk from it, so when g-into-f fails the bounds, f-into-g (the twin) is
        // a different merge and repair chain on the same edge (tried only within the budget)
        bool merged = try_merge(e);
        if (!merged && !S.error && within_budget() && S.e_alive[e] && S.e_alive[S.e_twin[e]]) merged = try_merge(S.e_twin[e]);
        if (merged) { ++accepted; ++here; fresh_ = false; }
        if (S.error) return accepted;
      }
      if (here == 0) break;
    }
    accepted += run_neighbours();
    if (!S.error) accepted += run_groups();
    if (!S.error) accepted += run_splits();
    if (!S.error) accepted += run_split_merges();
    return accepted;
  }

  // Last resort for faces still bent past the final bound once the loop and the pass are done
  // (validate()'s final check, kPlanarFinal = 2 eps, would fail the build): each such polygon is
  // cut along a diagonal into two pieces, each flat within the thick bound, that meet at an edge
  // no nearer coplanar than the hull's edges were, on the terms of every trial (settle). The
  // main loop lets a face bend up to kPlanarIteration (4 eps) between iterations and later merges
  // flatten most; fuzz seed 7, talk/float32: 3 of 6950 builds ended "failed" 2.4-2.7 eps bent (a
  // prism, a torus, a cone_disk). Only called when the final check finds such a face, so a
  // proper hull pays nothing. Returns the number of faces cut.
  // With `reflex`, the faces cut are those with a corner reflex past the final bound
  // (fitted_reflex on the input: the final check's convexity test) instead; a piece is kept only
  // convex (settle's shape test refuses reflex corners), and the cut may be a coplanar edge
  // (try_split's allowance).
  int run_bent(bool reflex = false) {
    if (S.exact || !S.safety_nets || S.error) return 0;
    ran_ = true;
    std::vector<int32_t> bent;
    std::string msg;
    for (int32_t f = 0; f < S.ffree.bump; ++f)
      if (S.f_alive[f] && (reflex ? reflex_past_bound(f) : !face_shape_ok(S, f, msg, kPlanarFinal))) bent.push_back(f);
    int cut = 0;
    for (int32_t x : bent) {
      if (S.error || !S.f_alive[x]) continue;
      std::vector<int32_t> loop;
      const int32_t e0 = S.f_edge[x];
      int32_t y = e0, steps = 0;
      do { loop.push_back(y); y = S.e_next[y]; } while (y != e0 && ++steps <= S.ecap);
      const int32_t m = int32_t(loop.size());
      if (reflex) {
        // the diagonals from the reflex corner first (the first corner's come first): on a big
        // face the trial budget ends long before the loop reaches them (a 55748-point capsule,
        // nightly large case 177, had a 2.003 eps corner on a face of many corners)
        int32_t v = -1;
        input_reflex(S, x, in_, &v);
        for (int32_t r = 0; r < m; ++r)
          if (S.e_head[loop[size_t(r)]] == v) { std::rotate(loop.begin(), loop.begin() + r, loop.end()); break; }
      }
      bool done = false;
      for (int32_t i = 0; i < m && !done && !S.error; ++i)
        for (int32_t j = i + 2; j < m && !done && !S.error; ++j) {
          if (i == 0 && j == m - 1) continue;  // adjacent corners
          if (trials_ >= kBentTrials) return cut;
          done = try_split(x, loop[size_t(i)], loop[size_t(j)], x, reflex ? 2 : 1);
        }
      cut += done ? 1 : 0;
    }
    return cut;
  }
  bool reflex_past_bound(int32_t f) const { return input_reflex(S, f, in_, nullptr) > kReflexFinal * double(S.eps); }

 private:
  State<T>& S;
  std::vector<uint8_t>& absorbed_;
  std::vector<int32_t>& ids_;
  TrialUndo<T> undo_;
  InputPoints in_;
  int trials_ = 0;
  bool ran_ = false;
  bool fresh_ = false;  // cand_ describes the current hull
  bool scanned_ = false;  // collect_candidates scanned every edge once
  std::vector<int32_t> touched_, redo_;  // faces kept trials wrote since; collect_candidates' edges
  std::vector<uint8_t> dirty_;
  // shape_ok's verdict of a face slot and the fingerprint of the loop it was computed for
  struct ShapeMemo { uint64_t key = 0; bool known = false, ok = false; };
  std::vector<ShapeMemo> shape_;
  std::vector<double> ax_, ay_, az_, bx_, by_, bz_, best_;  // absorbed_within's scratch
  bool within_budget() const { return trials_ < kMaxTrials; }
  int nb_end_ = 0;  // run_neighbours: trial count at which it stops
  bool nb_budget() const { return within_budget() && trials_ < nb_end_; }

  // The round loop every phase after the first shares: up to `rounds` rounds over the coplanar
  // candidates (collected afresh each round when `collect`, else only when a kept trial changed
  // the hull since the last collection: fresh_), each still-coplanar edge e = f->g handed to
  // trial(e, f, g) (true: a trial was kept); `budget` trials in all, and a round that keeps
  // nothing ends the phase (the next would see the same candidates).
  template <class Trial>
  int run_phase(int32_t budget, int rounds, bool collect, Trial trial) {
    int accepted = 0;
    nb_end_ = trials_ + budget;
    for (int round = 0; round < rounds && nb_budget(); ++round) {
      if (collect || !fresh_) collect_candidates();
      if (cand_.empty()) break;
      pending_.clear();
      for (const auto& c : cand_) pending_.push_back(c.second);
      int here = 0;
      for (const int32_t e : pending_) {
        if (!nb_budget()) break;
        if (!S.e_alive[e] || !S.f_alive[S.e_face[e]]) continue;
        const int32_t f = S.e_face[e], g = S.opposite_face(e);
        double s;
        new_scan();  // the trials before this one changed the mesh
        if (f == g || !measure(f, g, s) || s < -kCoplanarBand * double(S.eps)) continue;
        if (trial(e, f, g)) { ++accepted; ++here; fresh_ = false; }
        if (S.error) return accepted;
      }
      if (here == 0) break;
    }
    return accepted;
  }
  std::vector<std::pair<double, int32_t>> cand_;
  std::vector<Vec3<double>> pn_, pc_;  // collect_candidates: plane of each face slot
  std::vector<uint8_t> pok_;
  // measure: each face's plane_of once per scan (new_scan), by face slot; cstamp_ says which
  // scan fitted it, cok_ whether it has one
  std::vector<Vec3<double>> cn_, cc_;
  std::vector<int64_t> cstamp_;
  std::vector<uint8_t> cok_;
  int64_t ccall_ = 0;
  std::vector<int32_t> ring_, verts_, drop_f_, drop_i_, pending_;
  std::vector<std::array<double, 8>> hp_;  // cache_planes

  // Second phase, for coplanar edges no merge across them resolves (a gently curved cap: merging
  // f and g deletes a vertex 2-3 eps above the merged plane, or bends it past the bound): merge
  // f or g with another neighbour instead. The merged face's centroid moves away from the edge
  // f-g, so its measure can leave the strict band while each face stays thick-but-flat -- the
  // surface is cut into different flat pieces, not into fewer across the same edge. Neighbours
  // within kNeighbourBand eps of coplanar are tried, most coplanar first, at most
  // kNeighbourTries per face; try_merge's acceptance is unchanged (it counts the edge f-g among
  // the ring's edges, so a trial is kept only when the coplanar edges around it get fewer).
  int run_neighbours() {
    return run_phase(kNeighbourTrials, 4, true, [&](int32_t, int32_t f, int32_t g) {
      return try_neighbours(f, g) || (S.f_alive[f] && S.f_alive[g] && try_neighbours(g, f));
    });
  }


  // Third phase, for coplanar edges neither a merge across them nor a neighbour merge resolves:
  // merge f, g and a third face h in one trial (h a neighbour of f or g within kNeighbourBand eps
  // of coplanar with it, most coplanar first, at most kGroupTries per edge, both orders of f and
  // g). The typical case is a vertex v at an end of the edge f-g with three faces f, g, h: merging
  // f and g alone leaves v with two faces, its repair bends the merged polygon or notches it (a
  // reflex corner 10^2-10^4 eps deep on lens caps), while f, g and h together absorb v as one
  // flat face. Same acceptance as every trial (try_merge), kGroupTrials trials per pass.
  int run_groups() {
    return run_phase(kGroupTrials, 2, false, [&](int32_t e, int32_t, int32_t) { return try_group(e); });
  }


  // Fourth phase, for coplanar edges no merge resolves: split a polygon instead. A merged face
  // bent 1-2 eps (the main loop's and this pass's merges keep faces up to that) has its centroid
  // where the bend puts it; cut along a diagonal, each piece is flat and has its own centroid, so
  // a piece next to g can lie clearly below g's plane (and g's centroid below the piece's) while
  // the two pieces meet at a clearly convex fold -- the re-partition of a nearly flat patch that
  // no merge reaches (fuzz, talk/float32: lens caps and fans whose every merge bends or notches
  // the merged face). For the coplanar edge f-g each polygon x of f, g (four corners or more) is
  // cut along its diagonals, those from the edge's two ends first, at most kSplitTries per
  // polygon; same acceptance as every trial (a split deletes no vertex; the new edge counts
  // among the touched ones, so a fold within the strict band is refused), kSplitTrials trials
  // per pass, counted in stats["coplanar_splits"].
  int run_splits() {
    return run_phase(kSplitTrials, 2, false, [&](int32_t e, int32_t, int32_t) {
      return try_splits(e) || (S.e_alive[e] && S.f_alive[S.e_face[e]] && !S.error && try_splits(S.e_twin[e]));
    });
  }


  // Split trials of the polygon that owns half-edge e (see run_splits); true when one was kept.
  bool try_splits(int32_t e) {
    const int32_t x = S.e_face[e];
    std::vector<int32_t> loop;  // x's edges from e on
    int32_t y = e, steps = 0;
    do { loop.push_back(y); y = S.e_next[y]; } while (y != e && ++steps <= S.ecap);
    const int32_t m = int32_t(loop.size());
    if (m < 4) return false;
    // diagonal (i, j): between the heads of loop[i] and loop[j], i < j, not adjacent corners.
    // loop[0] = e ends at the edge's head, loop[m-1] at its tail: diagonals from those first.
    std::vector<std::pair<int32_t, int32_t>> diag;
    for (int32_t j = 2; j < m - 1; ++j) diag.emplace_back(0, j);
    for (int32_t i = 1; i < m - 2; ++i) diag.emplace_back(i, m - 1);
    for (int32_t i = 1; i < m - 1 && int32_t(diag.size()) < kSplitTries; ++i)
      for (int32_t j = i + 2; j < m - 1 && int32_t(diag.size()) < kSplitTries; ++j) diag.emplace_back(i, j);
    if (int32_t(diag.size()) > kSplitTries) diag.resize(size_t(kSplitTries));
    for (const auto& d : diag) {
      if (!nb_budget()) return false;
      if (try_split(x, loop[size_t(d.first)], loop[size_t(d.second)], S.opposite_face(e))) return true;
      if (S.error) return false;
    }
    return false;
  }

  // Whether face x may be cut from head(ea) to head(eb): room for the new slots, and the corners
  // not joined already (a second edge between the same two vertices is no polyhedron: a later
  // merge across one of them collapsed a face, Euler 1, fuzz).
  bool can_split(int32_t ea, int32_t eb) const {
    if (S.efree.bump + 2 > S.efree.cap || S.ffree.bump + 1 > S.ffree.cap) return false;
    const int32_t u0 = S.e_head[ea], w0 = S.e_head[eb];
    int32_t in = ea, steps = 0;
    do {
      const int32_t out = S.e_next[in];
      if (S.e_head[out] == w0) return false;
      in = S.e_twin[out];
    } while (in != ea && S.e_head[in] == u0 && ++steps <= S.ecap);
    return true;
  }

  // Cuts face x along the diagonal from head(ea) to head(eb) (edges of x, corners not adjacent,
  // can_split): x keeps the piece from head(ea) to head(eb), a new face the other; both are put
  // on the work list, x's points go to the orphans. Inside a trial (undo_.begin): the new slots
  // come from the bump pointers, which TrialUndo restores. False when a piece has no area.
  bool split_face(int32_t x, int32_t ea, int32_t eb) {
    const int32_t u = S.e_head[ea], w = S.e_head[eb];
    const int32_t a1 = S.e_next[ea], b1 = S.e_next[eb];
    const int32_t d = S.efree.bump++, dt = S.efree.bump++, x2 = S.ffree.bump++;
    S.e_alive[d] = 1; S.e_alive[dt] = 1;
    S.e_head[d] = u; S.e_head[dt] = w;
    S.e_twin[d] = dt; S.e_twin[dt] = d;
    S.f_ver[x2] = 0;
    S.f_alive[x2] = 1; S.f_seg[x2] = 0; S.f_cnt[x2] = 0; S.f_far[x2] = -1; S.f_fardist[x2] = T(0);
    S.f_visit[x2] = -1; S.f_nvis[x2] = -1; S.f_work[x2] = -1;
    for (int32_t* t = S.f_tri + 3 * size_t(x2); t != S.f_tri + 3 * size_t(x2) + 3; ++t) *t = -1;
    journal_face(S, x);
    for (int32_t q : {ea, eb, a1, b1}) journal_edge(S, q);
    // piece of x: a1 .. eb (u to w), closed by d (w -> u)
    S.e_next[eb] = d; S.e_prev[d] = eb; S.e_next[d] = a1; S.e_prev[a1] = d; S.e_face[d] = x;
    // new face: b1 .. ea (w to u), closed by dt (u -> w)
    S.e_next[ea] = dt; S.e_prev[dt] = ea; S.e_next[dt] = b1; S.e_prev[b1] = dt; S.e_face[dt] = x2;
    int32_t q = b1, guard = 0;
    do { journal_edge(S, q); S.e_face[q] = x2; q = S.e_next[q]; } while (q != dt && ++guard <= S.ecap);
    S.f_edge[x] = d;
    S.f_edge[x2] = dt;
    compute_plane(S, x);
    compute_plane(S, x2);
    // x's points (coplanar records) go to whichever piece or neighbour they are above
    S.dump_conflicts(x);
    S.add_work(x);
    S.add_work(x2);
    return !S.error && guard <= S.ecap && S.f_area[x] > T(0) && S.f_area[x2] > T(0);
  }

  // Repartitions the trial's orphans over the work list and ring_ (as try_merge does).
  bool repartition() {
    const int32_t nprimary = S.nwork;
    for (int32_t r : ring_)
      if (S.f_alive[r]) S.add_work(r);
    undo_.log_work(S);
    resolve_orphans(S, S.work, S.nwork, nprimary);
    return !S.error;
  }

  // The start of every trial: the ring of faces it may change (collect_ring), their coplanar
  // edges counted, their vertices listed (verts_), the undo log opened and the scratch lists
  // emptied. Returns the count settle compares against.
  int32_t begin_trial(int32_t f, int32_t g, int32_t h = -1) {
    collect_ring(f, g, h);
    int32_t before = 0;
    bool concave_before = false;  // not used: a trial may never leave a near-concave edge
    count_edges(ring_.data(), int32_t(ring_.size()), before, concave_before);
    verts_.clear();
    face_vertices(ring_.data(), int32_t(ring_.size()), &verts_, ++S.stamp);
    undo_.begin(S);
    S.norph = 0;
    ++S.wstamp;
    S.nwork = 0;
    return before;
  }

  // One split trial: face x cut from head(ea) to head(eb) (split_face); g: the face across the
  // coplanar edge, whose neighbourhood is counted too. Accepted when both pieces are flat and
  // convex (settle's shape test), no touched edge is near concave, and the touched edges count
  // fewer than `allowance` more coplanar ones than before: 0 (the coplanar pass's splits must
  // remove one), 1 for run_bent's cut of a bent face (no more than before), 2 for its cut of a
  // reflex one (the cut itself may be a coplanar edge: two convex pieces across a coplanar edge
  // are a convex hull's surface, a reflex polygon is not).
  bool try_split(int32_t x, int32_t ea, int32_t eb, int32_t g, int32_t allowance = 0) {
    ++trials_;
    if (!can_split(ea, eb)) return false;
    const int32_t before = begin_trial(x, g);
    bool ok = split_face(x, ea, eb);
    if (ok) ok = repartition();
    return settle(ok, before + allowance, true);
  }

  // Fifth phase: split, then merge. Merging f and g across e leaves a vertex v at an end of the
  // edge with two faces when its only other face h is a polygon holding both of v's remaining
  // edges; the repair then deletes v (which sticks out, or bends the merged face). Cutting h
  // along a diagonal from v first keeps v on three faces, and the merge deletes nothing (fuzz:
  // fans and polygon rings a few eps thick, whose only clean hulls Qhull's and an exhaustive
  // search find this way). Each end v of degree 3 whose third face has four corners or more,
  // at most kSplitTries diagonals from v; one trial each, same acceptance.
  int run_split_merges() {
    return run_phase(kSplitTrials, 1, false, [&](int32_t e, int32_t, int32_t) { return try_split_merges(e); });
  }


  bool try_split_merges(int32_t e) {
    const int32_t f = S.e_face[e], g = S.opposite_face(e);
    // the two ends: head(e) (the third face lies across e_next[e]) and tail(e) (across e_prev[e])
    for (int end = 0; end < 2; ++end) {
      const int32_t side = end == 0 ? S.e_next[e] : S.e_prev[e];
      const int32_t h = S.opposite_face(side);
      if (h == f || h == g) continue;
      // v of degree 3: the twin of `side` in h continues into g
      const int32_t t = S.e_twin[side];
      const int32_t in_h = end == 0 ? t : S.e_prev[t];  // h's edge whose head is v
      const int32_t other = end == 0 ? S.e_next[t] : S.e_prev[t];  // h's other edge at v
      if (S.opposite_face(other) != g) continue;
      int32_t m = 0, y = in_h;
      do { ++m; y = S.e_next[y]; } while (y != in_h && m <= S.ecap);
      if (m < 4) continue;
      int32_t eb = S.e_next[S.e_next[in_h]];  // corners two and more steps from v
      for (int k = 0; k < kSplitTries && k < m - 3; ++k, eb = S.e_next[eb]) {
        if (!nb_budget()) return false;
        if (try_split_merge(e, h, in_h, eb)) return true;
        if (S.error || !S.e_alive[e]) return false;
      }
    }
    return false;
  }

  bool try_split_merge(int32_t e, int32_t h, int32_t ea, int32_t eb) {
    ++trials_;
    if (!can_split(ea, eb)) return false;
    const int32_t f = S.e_face[e], g = S.opposite_face(e);
    const int32_t before = begin_trial(f, g, h);
    bool ok = split_face(h, ea, eb);
    if (ok) {
      merge_adjacent(S, f, e);
      if (!S.error) merge_faces(S);
      ok = !S.error && repartition();
    }
    return settle(ok, before, true);
  }

  // The group trials of edge e (see run_groups); true when one was kept.
  bool try_group(int32_t e) {
    const int32_t f = S.e_face[e], g = S.opposite_face(e);
    std::vector<std::pair<double, int32_t>> nb;  // (measure, third face)
    new_scan();
    for (int32_t x : {f, g}) {
      const int32_t e0 = S.f_edge[x];
      int32_t y = e0, steps = 0;
      do {
        const int32_t h = S.opposite_face(y);
        double s;
        if (h != f && h != g && measure(x, h, s) && s >= -kNeighbourBand * double(S.eps)) nb.emplace_back(s, h);
        y = S.e_next[y];
      } while (y != e0 && ++steps <= S.ecap);
    }
    std::sort(nb.begin(), nb.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
    std::vector<int32_t> seen;
    for (const auto& c : nb) {
      const int32_t h = c.second;
      if (std::find(seen.begin(), seen.end(), h) != seen.end()) continue;
      seen.push_back(h);
      if (int(seen.size()) > kGroupTries || !nb_budget()) break;
      if (!S.e_alive[e] || !S.f_alive[f] || !S.f_alive[g] || !S.f_alive[h]) return false;
      if (try_merge(e, h)) return true;
      if (S.error || !nb_budget()) return false;
      if (try_merge(S.e_twin[e], h)) return true;
      if (S.error) return false;
    }
    return false;
  }

  // Merges face x with one of its neighbours other than `other` (see run_neighbours); true when
  // a trial was kept.
  bool try_neighbours(int32_t x, int32_t other) {
    std::vector<std::pair<double, int32_t>> nb;
    new_scan();
    const int32_t e0 = S.f_edge[x];
    int32_t e = e0, steps = 0;
    do {
      const int32_t y = S.opposite_face(e);
      double s;
      if (y != x && y != other && measure(x, y, s) && s >= -kNeighbourBand * double(S.eps)) nb.emplace_back(s, e);
      e = S.e_next[e];
    } while (e != e0 && ++steps <= S.ecap);
    std::sort(nb.begin(), nb.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
    // a merge across a run of shared edges is one merge: each neighbour once
    std::vector<int32_t> seen;
    int tries = 0;
    for (const auto& c : nb) {
      const int32_t y = S.opposite_face(c.second);
      if (std::find(seen.begin(), seen.end(), y) != seen.end()) continue;
      seen.push_back(y);
      if (tries++ >= kNeighbourTries || !nb_budget()) break;
      if (try_merge(c.second)) return true;
      if (S.error || !nb_budget()) return false;
      if (try_merge(S.e_twin[c.second])) return true;
      if (S.error) return false;
    }
    return false;
  }

  // Every coplanar edge of the hull (one half-edge each: the lower id of the two), worst first
  // (ties by edge id). The first call scans every edge; later ones only the edges of the faces
  // kept trials touched since (touched_) and the earlier list: a trial changes the geometry of
  // its work-list faces only (the rest of its writes are conflict records), so an edge between
  // two untouched faces keeps its measure -- the same list as a full scan, at the cost of what
  // changed (on a 1e5-point sphere each full scan of its 540k edges cost ~30 ms, once per round
  // and phase).
  void collect_candidates() {
    fresh_ = true;
    const double eps = double(S.eps), band = -kCoplanarBand * eps;
    // A float prefilter with the hull's own planes (normals rounded once from double), 3 eps
    // wide: the oracles' planes differ from them by rounding and, for a bent polygon, by its
    // bend (< 2 eps). Each face's double plane is fitted once, when first needed.
    const int32_t F = S.ffree.bump;
    const bool full = !scanned_;
    if (full) pok_.assign(size_t(F), 2);  // 2: not fitted yet
    else pok_.resize(size_t(F), 2);
    pn_.resize(size_t(F));
    pc_.resize(size_t(F));
    auto plane = [&](size_t f) {
      if (pok_[f] == 2) pok_[f] = plane_of(int32_t(f), pn_[f], pc_[f]) ? 1 : 0;
      return pok_[f] == 1;
    };
    const T pre = T(-3.0 * eps);
    auto consider = [&](int32_t e) {
      const int32_t t = S.e_twin[e];
      const size_t f = size_t(S.e_face[e]), g = size_t(S.e_face[t]);
      if (f == g) return;
      const bool near = !(S.dist_point(int32_t(f), S.f_c[g]) < pre) || !(S.dist_point(int32_t(g), S.f_c[f]) < pre);
      if (!near || !plane(f) || !plane(g)) return;
      const double s = std::max(dot(pn_[f], pc_[g] - pc_[f]), dot(pn_[g], pc_[f] - pc_[g]));
      if (s >= band) cand_.emplace_back(s, e);
    };
    if (full) {
      cand_.clear();
      for (int32_t e = 0; e < S.efree.bump; ++e)
        if (S.e_alive[e] && S.e_twin[e] > e) consider(e);
    } else {
      dirty_.assign(size_t(F), 0);
      for (int32_t f : touched_) { dirty_[size_t(f)] = 1; pok_[size_t(f)] = 2; }
      // the earlier candidates between untouched faces stand as they are
      size_t m = 0;
      for (const auto& c : cand_) {
        const int32_t e = c.second;
        if (S.e_alive[e] && !dirty_[size_t(S.e_face[e])] && !dirty_[size_t(S.e_face[S.e_twin[e]])]) cand_[m++] = c;
      }
      cand_.resize(m);
      // every edge of a touched face again (an edge between two touched ones once)
      redo_.clear();
      for (int32_t f : touched_) {
        if (!S.f_alive[f]) continue;
        const int32_t e0 = S.f_edge[f];
        int32_t e = e0, steps = 0;
        do { redo_.push_back(std::min(e, S.e_twin[e])); e = S.e_next[e]; } while (e != e0 && ++steps <= S.ecap);
      }
      std::sort(redo_.begin(), redo_.end());
      redo_.erase(std::unique(redo_.begin(), redo_.end()), redo_.end());
      for (int32_t e : redo_)
        if (S.e_alive[e]) consider(e);
    }
    scanned_ = true;
    touched_.clear();
    std::sort(cand_.begin(), cand_.end(), [](const auto& a, const auto& b) { return a.first > b.first || (a.first == b.first && a.second < b.second); });
  }

  // Coplanar (and near-concave) edges among the edges of the faces in `faces`, each edge once;
  // an edge in the strict oracle's error band counts kStrictWeight times (so a merge that turns
  // two edges near -0.75 eps into one near 0 is not "fewer").
  void count_edges(const int32_t* faces, int32_t nf, int32_t& coplanar, bool& concave) {
    coplanar = 0;
    concave = false;
    const double band = -kCoplanarBand * double(S.eps), guard = kConcaveGuard * double(S.eps),
                 strict = -strict_band() * double(S.eps);
    const int32_t st = ++S.wstamp;  // f_work marks: faces already counted
    new_scan();
    for (int32_t k = 0; k < nf; ++k) {
      const int32_t f = faces[k];
      if (!S.f_alive[f] || S.f_work[f] == st) continue;
      S.f_work[f] = st;
      const int32_t e0 = S.f_edge[f];
      int32_t e = e0, steps = 0;
      do {
        const int32_t g = S.opposite_face(e);
        double s;
        if (S.f_work[g] != st && g != f && measure(f, g, s)) {
          if (s >= band) coplanar += s >= strict ? kStrictWeight : 1;
          if (s > guard) concave = true;
        }
        e = S.e_next[e];
      } while (e != e0 && ++steps <= S.ecap);
    }
  }

  // f, g and every face sharing an edge with either: the faces a merge and its repairs can change.
  // (h >= 0: a third face merged in the same trial, see run_groups; its neighbours too.)
  void collect_ring(int32_t f, int32_t g, int32_t h = -1) {
    ring_.clear();
    ring_.push_back(f);
    ring_.push_back(g);
    if (h >= 0) ring_.push_back(h);
    for (int32_t x : {f, g, h}) {
      if (x < 0) continue;
      const int32_t e0 = S.f_edge[x];
      int32_t e = e0, steps = 0;
      do { ring_.push_back(S.opposite_face(e)); e = S.e_next[e]; } while (e != e0 && ++steps <= S.ecap);
    }
    std::sort(ring_.begin(), ring_.end());
    ring_.erase(std::unique(ring_.begin(), ring_.end()), ring_.end());
  }

  // Face f is flat enough for a thick face: kThickPlanar eps on the working coordinates, or with
  // the input at hand kThickPlanarWork there and kThickPlanarInput on the input (the oracle's
  // own measure).
  bool flat_enough(int32_t f, std::string& msg) {
    if (!fine_input()) return face_shape_ok(S, f, msg, thick_planar());
    if (!face_shape_ok(S, f, msg, kThickPlanarWork)) return false;
    return !S.f_alive[f] || planar_deviation(S, f, double(S.eps), in_) <= kThickPlanarInput * double(S.eps);
  }

  // Appends the distinct vertices of the live faces in faces[0..nf) to out (marks: v_mark).
  void face_vertices(const int32_t* faces, int32_t nf, std::vector<int32_t>* out, int32_t st) {
    for (int32_t k = 0; k < nf; ++k) {
      const int32_t f = faces[k];
      if (!S.f_alive[f]) continue;
      const int32_t e0 = S.f_edge[f];
      int32_t e = e0, steps = 0;
      do {
        const int32_t v = S.e_head[e];
        if (S.v_mark[v] != st) { S.v_mark[v] = st; if (out) out->push_back(v); }
        e = S.e_next[e];
      } while (e != e0 && ++steps <= S.ecap);
    }
  }

  // Most reflex corner of face f, as tests/test_hull_impl_checks.py measures polygon convexity:
  // min over corners of (e_i x e_i+1) . n / (|e_i| + |e_i+1|) (negative when reflex). validate()
  // does not judge it (validate.h kReflexTol), but merging two of four nearly coplanar faces
  // around a vertex makes a reflex polygon whose dihedral test alone looks fine.
  double min_turn(int32_t f) {
    Vec3<double> n, c;
    if (!double_plane(S, f, n, c)) return 0;
    double m = INFINITY;
    const int32_t e0 = S.f_edge[f];
    int32_t e = e0, steps = 0;
    do {
      const Vec3<double> a = convert<double>(S.p[S.tail(e)]), v = convert<double>(S.p[S.e_head[e]]),
                         b = convert<double>(S.p[S.e_head[S.e_next[e]]]);
      const double l = length(v - a) + length(b - v);
      if (l > 0) m = std::min(m, dot(cross(v - a, b - v), n) / l);
      e = S.e_next[e];
    } while (e != e0 && ++steps <= S.ecap);
    return m;
  }

  // The supporting plane the oracles measure containment against: the fitted plane (double_plane:
  // Newell, or least squares when that is flatter for a bent polygon) moved out to the face's
  // highest corner. output_plane (the reported plane) keeps Newell's normal, which on a bent
  // merged face tilts the plane and puts the far corner of a curved cap up to ~eps higher.
  void support_plane(int32_t f, double o[4]) {
    Vec3<double> n, c;
    if (!double_plane(S, f, n, c)) { output_plane(S, f, o); return; }
    const double d = highest_corner(S, f, n, dot(n, c), [&](int32_t v) { return convert<double>(S.p[v]); });
    o[0] = n.x; o[1] = n.y; o[2] = n.z; o[3] = d;
  }

  // The input-fitted supporting plane (fit_plane on the input, moved out to the face's highest
  // input corner): the containment oracle's plane (oracles/containment.py output_planes).
  void input_support_plane(int32_t f, double o[4]) {
    Vec3<double> n, c;
    if (!fit_plane(S, f, double(S.eps), in_, n, c)) { output_plane(S, f, o); return; }
    const double d = highest_corner(S, f, n, dot(n, c), in_);
    o[0] = n.x; o[1] = n.y; o[2] = n.z; o[3] = d;
  }

  // The planes a trial's heights are measured against, once per settle (not once per point and
  // face): per live touched face, the supporting plane (support_plane) on the working
  // coordinates, or with fine_input the containment oracle's (input_support_plane) and the
  // containment pass's (output_plane).
  void cache_planes() {
    hp_.clear();
    const bool fine = fine_input();
    for (int32_t k = 0; k < S.nwork; ++k) {
      const int32_t f = S.work[k];
      if (!S.f_alive[f]) continue;
      std::array<double, 8> o{};
      if (fine) input_support_plane(f, o.data());
      else support_plane(f, o.data());
      output_plane(S, f, o.data() + 4);
      hp_.push_back(o);
    }
  }

  // Height of point i above the touched faces (cache_planes), in eps: on the working
  // coordinates; with fine_input the larger of the containment oracle's measure (the input
  // point against the input-fitted planes) and the containment pass's (the point it measures --
  // the input one unless rounding moved it by more than eps/4 -- against the output planes),
  // so a point absorbed within thick_outside() is neither reported nor re-inserted.
  double height_of(int32_t i) {
    Vec3<double> a, b;
    measured_points(i, a, b);
    const bool second = second_planes();
    double best = -INFINITY;
    for (const auto& o : hp_) {
      best = std::max(best, o[0] * a.x + o[1] * a.y + o[2] * a.z - o[3]);
      if (second) best = std::max(best, o[4] * b.x + o[5] * b.y + o[6] * b.z - o[7]);
    }
    return best / double(S.eps);
  }
  // The points height_of measures for point i: a against the first plane of each cache_planes
  // entry, b against the second. On the working coordinates both are the working point; with
  // fine_input a is the input point and b the point the containment pass measures (the input one
  // unless rounding moved it by more than eps/4).
  void measured_points(int32_t i, Vec3<double>& a, Vec3<double>& b) const {
    const Vec3<double> w = convert<double>(S.p[i]);
    a = b = w;
    if (!fine_input()) return;
    a = in_(i);
    if (std::max(std::fabs(a.x - w.x), std::max(std::fabs(a.y - w.y), std::fabs(a.z - w.z))) <= 0.25 * double(S.eps)) b = a;
  }
  // Whether height_of takes the second planes too: with fine_input (the containment pass's), and
  // on float64 working coordinates with the higher bound (the final containment pass's).
  bool second_planes() const { return fine_input() || fine_double(); }

  // height_of(i) <= thick_outside() for every point absorbed by earlier merges (ids_), evaluated
  // plane by plane over gathered copies of the points: the same products and maxima as
  // height_of, so the same verdict, but a plain sweep. (Each settle measures every absorbed
  // point against every touched face: on a 94k-point ring, 1.3e7 points x ~110 planes, most of
  // its build.)
  bool absorbed_within() {
    const size_t m = ids_.size();
    if (m == 0) return true;
    const double eps = double(S.eps), lim = thick_outside();
    const bool second = second_planes();
    for (auto* v : {&ax_, &ay_, &az_, &bx_, &by_, &bz_}) v->resize(m);
    for (size_t k = 0; k < m; ++k) {
      Vec3<double> a, b;
      measured_points(ids_[k], a, b);
      ax_[k] = a.x; ay_[k] = a.y; az_[k] = a.z;
      bx_[k] = b.x; by_[k] = b.y; bz_[k] = b.z;
    }
    best_.assign(m, -INFINITY);
    double* best = best_.data();
    for (const auto& o : hp_) {
      for (size_t k = 0; k < m; ++k) best[k] = std::max(best[k], o[0] * ax_[k] + o[1] * ay_[k] + o[2] * az_[k] - o[3]);
      if (second)
        for (size_t k = 0; k < m; ++k) best[k] = std::max(best[k], o[4] * bx_[k] + o[5] * by_[k] + o[6] * bz_[k] - o[7]);
    }
    for (size_t k = 0; k < m; ++k)
      if (best[k] / eps > lim) return false;
    return true;
  }

  // One trial: g (across e) merged into f -- and, with h >= 0, the face h merged into the result
  // in the same trial (run_groups) -- kept when the thick-face bounds hold (see the header).
  bool try_merge(int32_t e, int32_t h = -1) {
    ++trials_;
    const int32_t f = S.e_face[e], g = S.opposite_face(e);
    if (h == f || h == g) h = -1;
    const int32_t before = begin_trial(f, g, h);
    // the merge as the main loop does it: merge, settle the touched faces, repartition
    const int64_t merges0 = S.count.merges;
    merge_adjacent(S, f, e);
    if (!S.error && h >= 0) {
      // the merged face is the last one merge_adjacent put on the work list (a repair may have
      // carried on with a neighbour); h must still border it, else this trial is not a group
      const int32_t m = S.nwork > 0 ? S.work[S.nwork - 1] : -1;
      int32_t eh = -1;
      if (m >= 0 && S.f_alive[m] && S.f_alive[h] && m != h) {
        const int32_t e0 = S.f_edge[m];
        int32_t x = e0, steps = 0;
        do { if (S.opposite_face(x) == h) { eh = x; break; } x = S.e_next[x]; } while (x != e0 && ++steps <= S.ecap);
      }
      if (eh < 0) { undo_.undo(S); return false; }
      merge_adjacent(S, m, eh);
    }
    if (!S.error) merge_faces(S);
    // a corner the trial's own merge left folded (merge_faces removes folds only after merges of
    // its own)
    if (!S.error && remove_folds(S, merges0) && !S.error) merge_faces(S);
    bool ok = !S.error;
    if (ok) {
      const int32_t nprimary = S.nwork;
      for (int32_t r : ring_)
        if (S.f_alive[r]) S.add_work(r);
      undo_.log_work(S);
      resolve_orphans(S, S.work, S.nwork, nprimary);
      ok = !S.error;
    }
    return settle(ok, before, false, h >= 0);
  }

  // The touched faces' half-edge structure is sound: each loop closes through live edges of its
  // own face, with live twins that point back, and visits each vertex once. A trial whose repairs broke it (seen: a merge in
  // a neighbour trial left a face whose loop ran through another face's edges, fuzz nightly
  // 2026-12-15, a 442-point lens) is rolled back like any other; kept, it had ended the build
  // as "failed" at the final check, or looped in a later trial's walk of that face.
  bool loops_ok() {
    for (int32_t k = 0; k < S.nwork; ++k) {
      const int32_t f = S.work[k];
      if (!S.f_alive[f]) continue;
      const int32_t e0 = S.f_edge[f];
      if (e0 < 0 || e0 >= S.ecap || !S.e_alive[e0]) return false;
      const int32_t st = ++S.stamp;  // a face visits each vertex once
      int32_t e = e0, steps = 0;
      do {
        const int32_t t = S.e_twin[e];
        if (!S.e_alive[e] || S.e_face[e] != f || t < 0 || !S.e_alive[t] || S.e_twin[t] != e || S.e_face[t] == f) return false;
        if (S.v_mark[S.e_head[e]] == st) return false;
        S.v_mark[S.e_head[e]] = st;
        e = S.e_next[e];
      } while (e != e0 && ++steps <= S.ecap);
      if (steps > S.ecap) return false;
    }
    return true;
  }

  // A work face's shape bounds in settle: flat enough, and no corner reflex past the guard.
  bool shape_ok_uncached(int32_t f, std::string& msg) {
    const double eps = double(S.eps);
    return flat_enough(f, msg) && !(min_turn(f) < -kReflexGuard * eps && max_reflex(S, f) > kReflexAccept * eps);
  }
  // shape_ok_uncached, remembered per face for the pass. Every settle judges the whole work list,
  // and the faces around the merged pair (ring_) are on it only to take back points: a trial
  // leaves them as they were, and judging them again after every trial refits their planes. The
  // verdict depends on the loop alone (these bounds are constant within the pass), so it is kept
  // under the loop's fingerprint -- its vertices in order and the plane compute_plane left -- and
  // recomputed when that differs. A walk over the loop's indices is far cheaper than the fits.
  bool shape_ok(int32_t f, std::string& msg) {
    // A face the trial deleted has no shape. (Its stale loop used to be measured: min_turn
    // walked it up to the edge capacity when it no longer closed, 1.1e6 steps a time, which was
    // 2.2e9 of the ring's loop steps.)
    if (!S.f_alive[f]) return true;
    // FNV-1a over the loop's vertex ids, its first edge and the bits of its plane
    uint64_t h = 1469598103934665603ull;
    auto mix = [&h](uint32_t x) { h = (h ^ x) * 1099511628211ull; };
    const int32_t e0 = S.f_edge[f];
    int32_t e = e0, steps = 0;
    do {
      mix(uint32_t(S.e_head[e]));
      e = S.e_next[e];
    } while (e != e0 && ++steps <= S.ecap);
    mix(uint32_t(e0));
    const T plane[7] = {S.f_n[f].x, S.f_n[f].y, S.f_n[f].z, S.f_c[f].x, S.f_c[f].y, S.f_c[f].z, S.f_area[f]};
    uint32_t w[sizeof(plane) / 4];
    std::memcpy(w, plane, sizeof(plane));
    for (uint32_t x : w) mix(x);
    // sized by the face slots in use, not the pool's capacity (4e6 slots for 1e6 points)
    if (size_t(f) >= shape_.size()) shape_.resize(std::max(size_t(f) + 1, size_t(S.ffree.bump)));
    ShapeMemo& m = shape_[size_t(f)];
    if (m.known && m.key == h) return m.ok;
    m.ok = shape_ok_uncached(f, msg);
    m.key = h;
    m.known = true;
    return m.ok;
  }

  // Judges the trial on the real state (the bounds in the header) and keeps it or rolls it back;
  // ok: the trial itself succeeded; before: the coplanar edges of ring_ before it (count_edges).
  bool settle(bool ok, int32_t before, bool split = false, bool group = false) {
    std::string msg;
    ok = ok && loops_ok();
    for (int32_t k = 0; ok && k < S.nwork; ++k) ok = shape_ok(S.work[k], msg);
    // points now outside a touched face: absorbed when within the thick bound
    if (ok) cache_planes();
    drop_f_.clear();
    drop_i_.clear();
    for (int32_t k = 0; ok && k < S.nwork; ++k) {
      const int32_t w = S.work[k];
      if (!S.f_alive[w] || S.f_far[w] < 0) continue;
      const auto* r = S.seg + S.f_seg[w];
      for (int32_t j = 0; ok && j < S.f_cnt[w]; ++j) {
        T d;
        if (!outside(S, w, r[j].i, d)) continue;
        const double h = height_of(r[j].i);
        if (h > thick_outside()) ok = false;
        drop_f_.push_back(w);
        drop_i_.push_back(r[j].i);
      }
    }
    // vertices the merge and its repairs deleted (they are not orphans when deleted before)
    if (ok) {
      const int32_t st = ++S.stamp;
      face_vertices(S.work, S.nwork, nullptr, st);
      face_vertices(ring_.data(), int32_t(ring_.size()), nullptr, st);
      for (int32_t v : verts_) {
        if (S.v_mark[v] == st) continue;
        const double hv = height_of(v);
        if (hv > thick_outside()) { ok = false; break; }
        drop_i_.push_back(v);  // absorbed (drop_f_ is shorter: no conflict record to drop)
      }
    }
    // points absorbed by earlier merges must stay within the bound of the faces that moved
    if (ok) ok = absorbed_within();
    if (ok) {
      int32_t after = 0;
      bool concave_after = false;
      count_edges(S.work, S.nwork, after, concave_after);
      // no touched edge near concave, even where one was before: merging around a concave edge
      // can fold a face over (seen: an inward face whose corners stuck out 250 eps)
      ok = after < before && !concave_after;
      for (int32_t k = 0; ok && k < S.nwork; ++k)
        if (S.f_alive[S.work[k]] && !(S.dist_point(S.work[k], S.interior) < T(0))) ok = false;
    }
    if (!ok) {
      undo_.undo(S);
      return false;
    }
    undo_.keep(S);
    for (int32_t k = 0; k < S.nwork; ++k) touched_.push_back(S.work[k]);
    ++(split ? S.count.coplanar_splits : S.count.coplanar_merges);
    if (group) ++S.count.coplanar_groups;
    if (absorbed_.empty()) absorbed_.assign(size_t(S.n), 0);
    for (size_t k = 0; k < drop_f_.size(); ++k)
      S.drop_point(drop_f_[k], drop_i_[k], [this](int32_t ff, int32_t i, T& d) { return outside(S, ff, i, d); });
    for (int32_t i : drop_i_)
      if (!absorbed_[size_t(i)]) { absorbed_[size_t(i)] = 1; ids_.push_back(i); }
    return true;
  }
};

}  // namespace qh
