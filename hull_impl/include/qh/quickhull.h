// Quickhull (C. B. Barber, D. P. Dobkin, H. Huhdanpaa, "The Quickhull Algorithm for Convex Hulls",
// ACM TOMS 22(4), 1996) as presented in D. Gregorius, "The 3D Quickhull Algorithm" (GDC 2014):
//   build initial hull; while some conflict list is non-empty:
//     eye = the farthest conflict point; horizon (horizon.h); new faces fanned from the eye to the
//     horizon; merge non-convex edges (merge.h); repartition orphaned points to the new faces.
// Templated on the arithmetic type (float as physics engines use, or double).
//
// Magnitudes: the input is multiplied by an exact power of two 2^-k so that max|coord| lies in
// [0.5, 1); 1e300 cannot overflow and subnormals cannot underflow in the plane arithmetic.
// Epsilon and planes are reported back in input units (times 2^k). For float the rescaled input
// is then rounded to float.
#pragma once
#include <cfloat>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <utility>
#include <vector>

#include "coplanar_pass.h"
#include "epsilon.h"
#include "horizon.h"
#include "initial.h"
#include "merge.h"
#include "mesh.h"
#include "newell.h"
#include "pool.h"
#include "validate.h"
#include "walk.h"

namespace qh {

enum class Status { Ok = 0, Degenerate = 1, Failed = 2 };

struct Options {
  Strategy strategy = Strategy::Talk;
  double tolerance = 1e-4;  // input units; used by Absolute and Margin
  bool merge_larger = true;
  bool keep_plane = false;
  bool trace = false;
  int mutant = 0;  // planted bug for detection-power runs (mutants.h); 0 = none
  // The two safety nets beyond the talk: coplanar merges refused when they would drop a vertex
  // more than eps above (merge.h), and the final double-precision containment pass. Off under a
  // mutant (a net would hide the planted bug) and in a mutant's baseline build, so the two builds
  // differ by the planted bug alone.
  bool safety_nets = true;
  // The flat-input verdict of a failed build (Quickhull::flat_input_verdict); off in the nested
  // build that verdict runs, so it cannot recurse.
  bool flat_verdict = true;
};

struct TraceEntry {
  int32_t iteration = 0, eye = -1, new_faces = 0;
  int64_t merges = 0, repairs = 0;
  std::vector<int32_t> horizon;
  bool valid = true;
  std::string message;
};

struct Result {
  Status status = Status::Failed;
  int dimension = -1;
  std::string message;
  double epsilon = 0;
  std::vector<int32_t> face_sizes, face_indices;  // polygons of input indices, CCW from outside
  std::vector<double> planes;                     // F x 4: n, d with n . x = d (input units)
  std::vector<int32_t> vertex_ids;                // sorted
  std::vector<int32_t> outline;                   // degenerate dimension 2: polygon in order
  // compacted half-edge mesh
  std::vector<int32_t> edge_tail, edge_twin, edge_next, edge_prev, edge_face, face_edge;
  Counters count;
  int64_t pool_bytes = 0;
  int scale_exponent = 0;
  double seconds = 0, max_vertex_offset_eps = 0, max_concavity_eps = 0, max_coplanar_eps = 0;
  std::vector<TraceEntry> trace;
};

template <class T>
class Quickhull {
 public:
  // pts: n x 3 doubles, row-major, all finite (checked by the caller).
  Result build(const double* pts, int32_t n, const Options& opt) {
    auto t0 = std::chrono::steady_clock::now();
    Result R;
    absorbed_.clear();
    absorbed_ids_.clear();
    thick_outside_ = kThickOutside;
    reinserted_.clear();
    built_3d_ = false;
    flat_verdict_ = opt.flat_verdict;
    in_ = pts;
    run(pts, n, opt, R);
    if (R.status == Status::Failed && built_3d_) flat_input_verdict(R, "the 3-D build failed: " + R.message);
    R.count = S.count;
    R.pool_bytes = int64_t(arena.bytes());
    R.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return R;
  }

 private:
  State<T> S;
  Arena arena;
  std::vector<double> pd_store;
  // Points a thick face absorbed in the coplanar pass (coplanar_pass.h), or empty.
  std::vector<uint8_t> absorbed_;
  std::vector<int32_t> absorbed_ids_;
  double thick_outside_ = kThickOutside;  // CoplanarPass::thick_outside: the absorbed points' bound
  // How often the containment pass re-inserted each point (empty until the first), see there.
  std::vector<uint8_t> reinserted_;
  static constexpr uint8_t kProtectAfter = 2;
  bool built_3d_ = false;  // the initial tetrahedron was built (S holds the input and eps)
  bool flat_verdict_ = true;
  int64_t containment_passes_ = 0;  // containment_pass: moves the sample's offset
  // The oracles' floor under eps, the talk's at float64 (oracles/inputs.py as_epsilon): the eps
  // the checks of the unrounded input judge by (judge_eps), as eps = 0 (`extent` on input that
  // rounds to one float32 point) would call any width a failure the oracles accept.
  double judge_floor_ = 0, max_coord_ = 0;
  double judge_eps() const { return std::max(double(S.eps), judge_floor_); }
  // The Akl-Toussaint throw-away of the current build (initial.h): the final containment check
  // scans again for the points it kept, the others being inside by construction.
  Prefilter pre_;
  FaceGraph graph_;
  DualWalk walk_[2];
  const double* in_ = nullptr;  // the input of the current build (valid during build())
  int in_ex_ = 0;               // its rescale exponent (run())
  double in_k_ = 0;             // 2^-in_ex_ when a normal double (the product is exact), else 0

  void run(const double* pts, int32_t n, const Options& opt, Result& R) {
    if (n <= 0) { R.message = "no points"; return; }
    // exact power-of-two rescale
    // (four running maxima: one would chain every comparison on the previous one)
    double M = 0, m4[4] = {0, 0, 0, 0};
    const int64_t n3 = int64_t(n) * 3;
    int64_t i4 = 0;
    for (; i4 + 4 <= n3; i4 += 4)
      for (int q = 0; q < 4; ++q) m4[q] = std::max(m4[q], std::fabs(pts[i4 + q]));
    for (; i4 < n3; ++i4) m4[0] = std::max(m4[0], std::fabs(pts[i4]));
    M = std::max(std::max(m4[0], m4[1]), std::max(m4[2], m4[3]));
    int ex = 0;
    if (M > 0) std::frexp(M, &ex);
    R.scale_exponent = ex;
    in_ex_ = ex;
    in_k_ = ex > -1000 && ex < 1000 ? std::ldexp(1.0, -ex) : 0.0;
    const double scale_in = std::ldexp(1.0, -ex);  // exact
    // x * 2^-ex is exact when the factor is a normal double; otherwise ldexp (slow but exact)
    const bool mul_ok = ex > -1000 && ex < 1000;

    S.n = n;
    S.exact = opt.strategy == Strategy::Exact;
    S.merge_larger = opt.merge_larger;
    S.keep_plane = opt.keep_plane;
    S.ecap = int32_t(12 * int64_t(n) + 64);  // 2 x (2 x (3N - 6)) half-edges
    S.fcap = int32_t(4 * int64_t(n) + 32);   // 2 x (2N - 4) faces
    arena.begin_measure();
    S.carve(arena);
    arena.take<Vec3<T>>(n);
    if (S.exact) arena.take<double>(3 * size_t(n));
    if (!arena.allocate()) { R.message = "out of memory for the pool"; return; }
    S.carve(arena);
    S.seg = S.segbuf[0];
    S.segbump = 0;
    S.seglimit = std::min<int64_t>(S.segcap, int64_t(1) << 16);
    S.p = arena.take<Vec3<T>>(n);
    double* pd = S.exact ? arena.take<double>(3 * size_t(n)) : nullptr;
    Extents X;
    double mx[3] = {0, 0, 0}, lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    // Below ~1000 points the nested build of the filter costs what it saves (measured on balls
    // and cubes); from 1024 on it pays, and campaign cases (up to 2000 points) exercise it.
    const bool want_filter = !S.exact && n >= 1024;
    // x * 2^-ex is exact; rounding it to T is the only rounding of the input. `exact` decides
    // every side on the original doubles (only rescaled by a power of two): judging float-rounded
    // input exactly would be exact about a different point set.
    if (mul_ok) {
      for (int32_t i = 0; i < n; ++i) {  // straight-line, vectorised
        const double* x = pts + 3 * size_t(i);
        S.p[i].x = T(x[0] * scale_in); S.p[i].y = T(x[1] * scale_in); S.p[i].z = T(x[2] * scale_in);
      }
      if (pd) for (int64_t i = 0; i < n3; ++i) pd[i] = pts[i] * scale_in;
    } else {
      for (int32_t i = 0; i < n; ++i) {
        const double* x = pts + 3 * size_t(i);
        S.p[i] = {T(std::ldexp(x[0], -ex)), T(std::ldexp(x[1], -ex)), T(std::ldexp(x[2], -ex))};
      }
      if (pd) for (int64_t i = 0; i < n3; ++i) pd[i] = std::ldexp(pts[i], -ex);
    }
    std::memset(S.v_mark, 0xff, sizeof(int32_t) * size_t(n));  // all ones: -1
    std::memset(S.v_readded, 0, size_t(n));
    // extents of the rounded points: from the prefilter's extreme points when there is one
    Extremes13 xt;
    if (want_filter) {
      xt = find_extremes();
      for (int k = 0; k < 3; ++k) {
        lo[k] = double(component(S.p[xt.lo[k]], k));
        hi[k] = double(component(S.p[xt.hi[k]], k));
      }
    } else {
      for (int32_t i = 0; i < n; ++i)
        for (int k = 0; k < 3; ++k) {
          const double v = double(component(S.p[i], k));
          lo[k] = std::min(lo[k], v);
          hi[k] = std::max(hi[k], v);
        }
    }
    for (int k = 0; k < 3; ++k) mx[k] = std::max(std::fabs(lo[k]), std::fabs(hi[k]));
    S.pd = pd;
    X.M = std::max(mx[0], std::max(mx[1], mx[2]));
    X.S = mx[0] + mx[1] + mx[2];
    judge_floor_ = 3 * X.S * DBL_EPSILON;
    max_coord_ = X.M;
    X.diag = std::sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) * (hi[1] - lo[1]) + (hi[2] - lo[2]) * (hi[2] - lo[2]));
    const double eps_w = strategy_epsilon(opt.strategy, X, sizeof(T) == 4, opt.tolerance * scale_in);
    S.eps = T(eps_w);
    S.diag = X.diag;
    S.mutant = opt.mutant;
    S.safety_nets = opt.safety_nets && opt.mutant == 0;
    if (S.mutant == kTinyEpsilon) S.eps = T(eps_w * 1e-3);
    if (S.mutant == kAbsoluteEpsilon) S.eps = T(1e-6 * scale_in);  // 1e-6 in input units
    R.epsilon = std::ldexp(double(S.eps), ex);

    pre_ = Prefilter();
    if (want_filter) make_prefilter(pre_, xt);
    InitialResult I = initial_hull(S, &pre_);
    if (I.dimension < 0) { R.message = "pool exhausted building the initial hull"; return; }
    if (I.dimension < 3) {
      if (!unrounded_flat(I.dimension, R.message)) return;  // status failed, with the message
      R.status = Status::Degenerate;
      R.dimension = I.dimension;
      R.message = std::string("all points are ") + kFlatWhat[I.dimension] + " within epsilon";
      R.vertex_ids = I.ids;
      if (I.dimension == 2) R.outline = I.ids;
      std::sort(R.vertex_ids.begin(), R.vertex_ids.end());
      return;
    }
    built_3d_ = true;
    std::string msg;
    if (opt.trace && !validate(S, msg)) { R.message = "initial hull: " + msg; return; }
    // main loop. Each eye leaves the conflict lists, except a vertex deleted by a topological
    // repair, which is repartitioned; the cap turns a (never observed) livelock into "failed".
    const int64_t max_iter = 4 * int64_t(n) + 16;
    int64_t it = 0;
    for (int round = 0;; ++round) {
      if (!main_loop(opt, R, it, max_iter, msg)) return;
      // Final containment pass in double against the planes the hull reports: a point more than
      // eps outside goes back as a conflict point and the loop resumes (a few rounds at most);
      // more than 2 eps outside after that, the build fails rather than return it as ok.
      const int32_t bad = containment_pass(round < 10, msg);
      if (bad == 0) break;
      if (bad < 0) { R.message = "final check: containment: " + msg; return; }
    }
    ValidateReport rep;
    if (!validate(S, msg, &rep, true) && S.mutant != kSkipValidate) {
      // a face left bent past the final bound: cut it (coplanar_pass.h run_bent), then the
      // containment check and the final check once more
      std::string msg2;
      bool again = false;
      if (S.safety_nets && !S.exact && rep.bent_face >= 0) {
        CoplanarPass<T> pass(S, absorbed_, absorbed_ids_);
        pass.set_input(InputPoints{in_, in_k_, in_ex_});
        if (pass.run_bent() > 0 && !S.error && (pass.run(), !S.error)) {
          const int32_t bad = containment_pass(false, msg2);
          if (bad < 0) { R.message = "final check: containment: " + msg2; return; }
          again = validate(S, msg2, &rep, true);
          if (!again) msg = msg2;
        }
      }
      // A face still bent past 2 eps from its least-squares plane through the centroid (none cut,
      // or no flat diagonal) may be flat within 2 eps by its Chebyshev plane, which the planarity
      // oracle accepts as well (newell.h chebyshev_bend): the cut is tried first, as its pieces
      // measure flat by every plane (fuzz, talk, seeds 1 and 7-9: taking the Chebyshev plane
      // before the cut left two more hulls with a coplanar edge).
      // Then every input point is judged against the reported planes once more
      // (bent_planes_contain).
      if (!again && S.safety_nets && !S.exact && rep.bent_face >= 0) {
        std::string msg3;
        again = validate(S, msg3, &rep, true, true) && bent_planes_contain(msg3);
        if (!again) msg = msg3;
      }
      if (!again) { R.message = "final check: " + msg; return; }
    }
    // Convex polygons, as the convexity oracle measures them (coplanar_pass.h fitted_reflex, on
    // the input, in the oracle's plane): a face with a corner reflex past 2 eps is cut along a
    // diagonal into convex pieces (run_bent), then containment and the final check once more;
    // with no such cut, the build fails (validate() keeps no reflex bound: it measures on the
    // working Newell planes, where long thin faces of box grids read reflex that their fitted
    // planes do not show).
    if (S.safety_nets && !S.exact && S.mutant != kSkipValidate) {
      std::string why;
      if (!reflex_free(why)) {
        CoplanarPass<T> pass(S, absorbed_, absorbed_ids_);
        pass.set_input(InputPoints{in_, in_k_, in_ex_});
        bool fixed = false;
        const int cuts = pass.run_bent(true);
        if (cuts > 0 && !S.error) {
          std::string msg2;
          const int32_t bad = containment_pass(false, msg2);
          if (bad < 0) { R.message = "final check: containment: " + msg2; return; }
          fixed = validate(S, msg2, &rep, true) && reflex_free(why);
          if (!fixed && why.empty()) why = msg2;
        }
        if (!fixed) { R.message = "final check: " + why; return; }
        S.count.reflex_cuts += cuts;
      }
    }
    if (S.safety_nets && !S.exact && !outward_in_input(msg)) { R.message = "final check: " + msg; return; }
    if (S.safety_nets && !S.exact && S.mutant != kSkipValidate && !convex_in_input(msg)) { R.message = "final check: " + msg; return; }
    if (S.safety_nets && !S.exact && S.mutant != kSkipValidate && !flat_in_input(msg)) { R.message = "final check: " + msg; return; }
    if (S.eps > 0) {
      R.max_vertex_offset_eps = rep.max_vertex_offset / double(S.eps);
      R.max_concavity_eps = rep.max_concavity / double(S.eps);
      R.max_coplanar_eps = rep.max_coplanar / double(S.eps);
    }
    emit(R, ex);
    R.status = Status::Ok;
    R.dimension = 3;
  }

  // No face with a corner reflex past kReflexFinal eps (coplanar_pass.h fitted_reflex, on the
  // input when it is at hand); else false with `msg` naming the face and vertex.
  bool reflex_free(std::string& msg) {
    const double eps = double(S.eps);
    const InputPoints ip{in_, in_k_, in_ex_};
    for (int32_t f = 0; f < S.ffree.bump; ++f) {
      if (!S.f_alive[f]) continue;
      int32_t v = -1;
      const double r = input_reflex(S, f, ip, &v);
      if (r > kReflexFinal * eps) {
        msg = "face " + std::to_string(f) + " is not convex at vertex " + std::to_string(v) + " (" + std::to_string(r / eps) + " eps reflex in its fitted plane)";
        return false;
      }
    }
    msg.clear();
    return true;
  }

  // Every input point within 2 eps of the reported plane of every face, for a hull the final
  // check accepts by a Chebyshev plane: that acceptance turns a build that failed into an ok one,
  // and it is kept only for a hull without the containment pass's allowance near corners (a
  // point within 2 eps of the surface, above a sliver's extended plane: an 880-point prism 18 eps
  // thick, seed 1, float32, had one 5.6 eps above a sliver triangle's plane and stays failed).
  // Beyond 2^26 point-plane tests, only the faces bent past the bound by their least-squares
  // plane. Points as the containment pass measures them (measured_point).
  bool bent_planes_contain(std::string& msg) {
    std::string why;
    int64_t live = 0;
    for (int32_t f = 0; f < S.ffree.bump; ++f) live += S.f_alive[f] != 0;
    const bool every = live * int64_t(S.n) <= (int64_t(1) << 26);
    for (int32_t f = 0; f < S.ffree.bump; ++f) {
      if (!S.f_alive[f] || (!every && face_shape_ok(S, f, why, kPlanarFinal))) continue;
      double o[4];
      output_plane(S, f, o);
      for (int32_t i = 0; i < S.n; ++i) {
        const Vec3<double> q = measured_point(i);
        const double h = o[0] * q.x + o[1] * q.y + o[2] * q.z - o[3];
        if (h > 2 * double(S.eps)) {
          msg = "a face is flat within 2 eps only by its Chebyshev plane, and point " + std::to_string(i) + " lies " + std::to_string(h / double(S.eps)) + " eps above the reported plane of face " + std::to_string(f);
          return false;
        }
      }
    }
    return true;
  }

  // Beyond the talk: an eye whose horizon is no simple loop (the talk's "A Pinched Horizon": the
  // visible faces touch at a vertex, or enclose a face that is not visible) is left out of the
  // hull when it is within kThickOutside eps of every face it sees. That is the fat-plane gray
  // zone: such an eye sees its faces by 1-2 eps and the faces around the pinch vertex within
  // eps too, so no cone over a simple horizon exists without folding over them; before, the
  // build ended "failed" (fuzz seeds 7 and 8, talk/float32: a 1223-point capsule, eye 1.5 eps
  // above two faces; a 551-point sphere, 1.3 eps). It is kept as a point a thick face absorbed
  // (coplanar_pass.h): the final containment pass leaves it within that bound and judges it
  // against the final hull's planes like every point, failing the build past 2 eps. Counted in
  // stats["eyes_deferred"].
  bool defer_eye(int32_t eye) {
    if (!S.safety_nets || S.exact) return false;
    const T lim = T(kThickOutside) * S.eps;
    for (int32_t k = 0; k < S.nvis; ++k)
      if (!(S.dist(S.vis[k], eye) <= lim)) return false;
    absorb(eye);
    ++S.count.eyes_deferred;
    return true;
  }
  void absorb(int32_t eye) {
    if (absorbed_.empty()) absorbed_.assign(size_t(S.n), 0);
    if (!absorbed_[size_t(eye)]) { absorbed_[size_t(eye)] = 1; absorbed_ids_.push_back(eye); }
  }
  // Beyond the talk: an eye whose cone would be inverted (horizon.h folded_fan_edges: a fan
  // triangle facing against the visible face it replaces, over a neighbour the eye is more than
  // kInvertedWiden eps below) is left out like a deferred eye, and the final containment pass
  // judges it. Such an eye lies far beyond its face's edge and a few eps above the face's plane
  // extended there, but below the face it lies over: where the two planes disagree by more than
  // the tolerance, no cone over their edge is convex. Glued on anyway, the inverted triangle
  // seeded merges that bent faces 1e3-8e5 eps (nightly large cases, talk/float32, seed
  // 2026121505: a 14024-point cluster, a 3041-point polygon ring, a 7736-point coplanar cloud).
  // Counted in stats["eyes_inverted"].
  void leave_inverted_eye(int32_t eye) {
    absorb(eye);
    ++S.count.eyes_inverted;
  }
  // An eye that does not become a vertex leaves its face's conflict list (the face re-elects its
  // farthest point by the fat-plane test).
  void drop_eye(int32_t f0, int32_t eye) {
    S.drop_point(f0, eye, [this](int32_t f, int32_t i, T& d) { return outside(S, f, i, d); });
  }

  bool main_loop(const Options& opt, Result& R, int64_t& it, int64_t max_iter, std::string& msg) {
    for (;; ++it) {
      if (it >= max_iter) { R.message = "iteration limit reached (repairs keep re-adding points)"; return false; }
      int32_t f0 = -1, eye = -1;
      T bd = 0;
      while (S.nheap > 0 && !S.heap_valid(S.heap[0])) S.heap_pop();
      if (S.nheap > 0) { f0 = S.heap[0].f; eye = S.f_far[f0]; bd = S.f_fardist[f0]; }
      (void)bd;
      if (f0 < 0) break;
      const int64_t m0 = S.count.merges, r0 = S.count.repairs_edge + S.count.repairs_triangle;
      ++S.count.iterations;
      if (coincides_with_vertex(eye, f0)) {
        // an eye within eps of a hull vertex adds only a zero-length edge: it is already on the
        // hull (within eps), so it leaves the conflict lists without becoming a vertex
        drop_eye(f0, eye);
        continue;
      }
      bool horizon_shape = false, inverted = false;
      const bool horizon_ok = build_horizon(S, eye, f0, msg, &horizon_shape, &inverted);
      if (horizon_ok && inverted) {  // set only with safety_nets and not exact (build_horizon)
        leave_inverted_eye(eye);
        drop_eye(f0, eye);
        continue;
      }
      if (!horizon_ok && horizon_shape && defer_eye(eye)) {
        drop_eye(f0, eye);
        continue;
      }
      if (horizon_ok && eye_on_horizon(eye)) {
        drop_eye(f0, eye);
        continue;
      }
      if (!horizon_ok || !add_point(eye, msg)) {
        R.message = "iteration " + std::to_string(it) + ": " + msg;
        if (opt.trace) record(R, it, eye, m0, r0, false, R.message);
        return false;
      }
      if (opt.trace) {
        // The record says whether the whole hull is valid after this iteration; an invalid one
        // does not end the build. Plain mode runs on through such a state (most are transient:
        // a face facing inward for an iteration until a merge or a widened horizon covers it),
        // and trace mode must give the same answer: ending at the first invalid iteration made
        // 23 of 3000 builds (fuzz seed 7, talk/float32) "failed" or "degenerate" where plain
        // mode returned a clean "ok". The checks that end a plain build end a traced one too.
        std::string why;
        const bool ok = validate(S, why);
        record(R, it, eye, m0, r0, ok, ok ? "" : why);
      }
    }
    // No conflict points left: merge the coplanar edges refused merges left, where the merged
    // face can absorb what it covers (coplanar_pass.h). It leaves no conflict points either.
    CoplanarPass<T> pass(S, absorbed_, absorbed_ids_);
    pass.set_input(InputPoints{in_, in_k_, in_ex_});
    pass.run();
    thick_outside_ = pass.thick_outside();
    if (S.error) { R.message = std::string("coplanar pass: ") + S.error; return false; }
    // a hull left with coplanar edges may be thin input: a blob, a needle or a slab within the
    // thick bound of a point, a line or a plane (coplanar_pass.h kThinVerdict)
    Vec3<double> a, nrm;
    const bool thin = S.safety_nets && !S.exact && pass.left();
    std::vector<int32_t> ids;
    const int low = thin ? thin_point_or_line(S, ids) : -1;
    if (low >= 0) {
      const char* what[2] = {"coincident", "collinear"};
      R.status = Status::Degenerate;
      R.dimension = low;
      R.message = std::string("all points are ") + what[low] + " within epsilon";
      R.vertex_ids = ids;
      return false;
    }
    if (thin && flat_hull(S, a, nrm)) {
      flat_result(R, a, nrm, "all points are coplanar within epsilon");
      return false;
    }
    // the same verdict with the degenerate_status oracle's measure, half-width (see above)
    if (S.safety_nets && !S.exact && pass.left() && flat_input_verdict(R, "coplanar edges left")) return false;
    return true;
  }

  // A defined way out beyond the talk for a failed build, and for a build left with coplanar
  // edges: when every input point lies within kFlatFailed eps of one plane, the input is
  // coplanar within the tolerance and the result is `degenerate`, dimension 2, like a flat
  // initial tetrahedron. Fat planes cannot resolve a hull that thin: its opposite faces are
  // within eps of each other's planes, so every edge tests coplanar, each new eye's fan merges
  // straight back and its repairs delete it again (fuzz, seed 7, talk/float32: 50 of the 77
  // "iteration limit" builds were slabs at most 2 eps half-thick). The flat-hull verdict of the
  // coplanar pass (coplanar_pass.h flat_hull) asks for a slab 1.75 eps wide in all; this one
  // measures half-width, as the degenerate_status oracle does, which refutes a flat verdict only
  // beyond 2 eps; it is measured on the unrounded input, along the directions the oracle uses
  // (below), so the margin is small.
  static constexpr double kFlatFailed = 1.9;
  // Input point i, rescaled like S.p but not rounded (the degenerate_status oracle measures the
  // unrounded input: rounded to float, a cluster a few eps wide can look flat across).
  Vec3<double> input_point(int32_t i) const {
    const double* x = in_ + 3 * size_t(i);
    if (in_k_ > 0) return {x[0] * in_k_, x[1] * in_k_, x[2] * in_k_};
    return {std::ldexp(x[0], -in_ex_), std::ldexp(x[1], -in_ex_), std::ldexp(x[2], -in_ex_)};
  }

  // the flat verdicts' names, by dimension
  static constexpr const char* kFlatWhat[3] = {"coincident", "collinear", "coplanar"};
  // How far rounding to T moved input point i (largest coordinate difference); 0 without input.
  double rounding_move(int32_t i) const {
    if (!in_) return 0;
    const Vec3<double> d = input_point(i) - convert<double>(S.p[i]);
    return std::max(std::fabs(d.x), std::max(std::fabs(d.y), std::fabs(d.z)));
  }
  // Did float32 rounding move some input point by more than a quarter eps (per coordinate)?
  bool rounding_moved() const {
    if (sizeof(T) != 4 || !in_) return false;
    const double q = 0.25 * judge_eps();
    // float32 rounds a coordinate by at most half an ulp, 2^-24 of the largest magnitude (with
    // the rescaled extremes' own rounding, ~1e-7 of it): `talk`'s eps is 6 of those, so the scan
    // below never runs for it
    if (std::ldexp(max_coord_, -24) * (1 + 1e-6) <= q) return false;
    for (int32_t i = 0; i < S.n; ++i)
      if (rounding_move(i) > q) return true;
    return false;
  }
  // A flat verdict of the initial hull (dimension < 3) is made on the working points. Where
  // float32 rounding moved an input point by more than a quarter eps (eps below the input's
  // float32 resolution: `extent` or `absolute` far off the origin), the unrounded input is
  // measured too: its half-width about its least-squares point, line or plane (mid-range along
  // the normal for a plane), and beyond 2 eps -- where the degenerate_status oracle refutes a
  // flat verdict -- the build fails rather than call a solid flat (fuzz seed 7, float32, 1500
  // each: 31 `extent` and 26 `absolute` verdicts refuted). The least-squares witness is not the
  // thinnest, so this can fail an input the oracle would call flat, never the reverse.
  bool unrounded_flat(int dim, std::string& msg) {
    if (!S.safety_nets || S.n < 2 || !rounding_moved()) return true;
    const double eps = judge_eps();
    Scatter sc = scatter_of(S.n, [&](int64_t i) { return input_point(int32_t(i)); });
    double half = 0;
    if (dim == 2) {
      Vec3<double> n = smallest_eigenvector(sc.a);
      n = n * (1.0 / length(n));
      double l = INFINITY, h = -INFINITY;
      for (int32_t i = 0; i < S.n; ++i) { const double t = dot(n, input_point(i)); l = std::min(l, t); h = std::max(h, t); }
      half = 0.5 * (h - l);
    } else if (dim == 1) {
      Vec3<double> d = largest_eigenvector(sc.a);
      d = d * (1.0 / length(d));
      for (int32_t i = 0; i < S.n; ++i) {
        const Vec3<double> x = input_point(i) - sc.c;
        half = std::max(half, length(x - d * dot(x, d)));
      }
    } else {
      for (int32_t i = 0; i < S.n; ++i) half = std::max(half, length(input_point(i) - sc.c));
    }
    if (!(half > 2 * eps)) return true;
    msg = std::string("all points are ") + kFlatWhat[dim] + " within epsilon after float32 rounding only: the unrounded input is " + std::to_string(half / eps) + " eps off its least-squares " + (dim == 2 ? "plane" : dim == 1 ? "line" : "centre") + " (eps is below the input's float32 resolution)";
    return false;
  }

  // Point i as the containment pass measures it: the unrounded input point, as the containment
  // oracle measures it (float32 rounding moves a point by up to ~0.2 eps: an 11-point cone came
  // out ok with a point 1.97 eps outside in the rounded coordinates and 2.007 in the input's) --
  // unless rounding moved it by more than a quarter eps: re-inserting the rounded point cannot
  // bring the input's inside, and with `absolute` far off the origin (eps below float32
  // rounding) every point re-inserted, round after round, until "conflict buffer full" (fuzz: 23
  // of 1500 such builds). Then the working point.
  Vec3<double> measured_point(int32_t i) const {
    return in_ && rounding_move(i) <= 0.25 * double(S.eps) ? input_point(i) : convert<double>(S.p[i]);
  }

  // Height of q over face f's plane o (n, d), for a float64 build's verdicts at 2 eps: there
  // eps is 3-12 ulps of the coordinates and a double evaluation of n . q - d rounds by about an
  // ulp of them (a tenth of eps), so a point measured 1.985 eps out can be 2.056 eps out
  // (fuzz seed 7, talk/float64, an 8-point sphere of coincident pairs, cycled through five
  // containment rounds and returned ok with it; the containment oracle measures triangles by
  // their exact planes). A triangle: its exact plane, orient3d(a, b, c, q) as an exact
  // expansion over the exactly rounded |(b - a) x (c - a)|; a polygon: the plane o taken as
  // exact, its products by Two-Product (predicates.h plane_height). Either is within a few
  // ulps of the height itself. An expansion product that underflows (subnormal jitter in the
  // input: differences whose rounding errors are ~2^-1074) loses bits below 2^-1022 only, which
  // orient3d's sign would need (predicates.h may_underflow) but a height compared with 2 eps does
  // not: the working coordinates are scaled to [0.5, 1) and eps is at least an ulp of them. NaN
  // for a triangle without area (the caller keeps its double value).
  double accurate_height(int32_t f, const double o[4], const Vec3<double>& q) const {
    const double x[3] = {q.x, q.y, q.z};
    const int32_t e0 = S.f_edge[f];
    if (S.e_next[S.e_next[S.e_next[e0]]] != e0) return exact::plane_height(o, o[3], x);
    const Vec3<double> A = measured_point(S.e_head[e0]), B = measured_point(S.e_head[S.e_next[e0]]),
                       C = measured_point(S.e_head[S.e_prev[e0]]);
    const double a[3] = {A.x, A.y, A.z}, b[3] = {B.x, B.y, B.z}, c[3] = {C.x, C.y, C.z};
    double t[512], nn[3];
    const int nt = exact::orient3d_expansion(a, b, c, x, t);
    exact::cross_rounded(a, b, c, nn);
    const double len = std::sqrt(nn[0] * nn[0] + nn[1] * nn[1] + nn[2] * nn[2]);
    if (!(len > 0) || !std::isfinite(len)) return NAN;
    const double h = exact::estimate(nt, t) / len;
    return nn[0] * o[0] + nn[1] * o[1] + nn[2] * o[2] < 0 ? -h : h;
  }
  // How far a double height of q can be from accurate_height's: 16 ulps of the terms summed
  // (the evaluation rounds each of them, and the plane itself is rounded per coefficient).
  static double height_rounding(const Vec3<double>& q, double d) {
    return 16 * DBL_EPSILON * (std::fabs(q.x) + std::fabs(q.y) + std::fabs(q.z) + std::fabs(d));
  }

  // Smallest-eigenvector normal of the working points ids[0..m).
  Vec3<double> lsq_normal(const int32_t* ids, int32_t m) const {
    Scatter s = scatter_of(m, [&](int64_t k) { return convert<double>(S.p[ids[k]]); });
    return smallest_eigenvector(s.a);
  }

  bool flat_input_verdict(Result& R, const std::string& why) {
    if (!flat_verdict_ || !S.safety_nets || S.exact || !(S.eps > 0) || S.n < 3 || !in_) return false;
    {
      // cheapest exit: the hull's vertices (input points, whatever state the build left) are
      // wider than the slab along their own least-squares normal, with room for that normal
      // being a poor one (the width of a subset of the input bounds the input's from below)
      std::vector<int32_t> vs;
      hull_vertices(S, vs);
      if (vs.size() >= 4) {
        const Vec3<double> w = lsq_normal(vs.data(), int32_t(vs.size()));
        double l = INFINITY, h = -INFINITY;
        for (int32_t v : vs) {
          const double t = dot(w, convert<double>(S.p[v]));
          l = std::min(l, t);
          h = std::max(h, t);
        }
        if (h - l > 16 * kFlatFailed * double(S.eps) * length(w)) return false;
      }
    }
    std::vector<Vec3<double>> q(static_cast<size_t>(S.n));
    for (int32_t i = 0; i < S.n; ++i) q[size_t(i)] = input_point(i);
    Scatter sc = scatter_of(S.n, [&](int64_t i) { return q[size_t(i)]; });
    Vec3<double> lsq = smallest_eigenvector(sc.a);
    lsq = lsq * (1.0 / length(lsq));
    // width of the input along unit direction d: [l, h] of d . p
    double l, h;
    auto extent = [&](Vec3<double> d) {
      l = INFINITY; h = -INFINITY;
      for (const Vec3<double>& x : q) {
        const double t = dot(d, x);
        l = std::min(l, t);
        h = std::max(h, t);
      }
    };
    // cheap exit first: on a slab the least-squares width is within a small factor of the
    // least one (measured <= 1.5), and nothing else should pay for the nested build
    extent(lsq);
    if (!(h - l <= 8 * kFlatFailed * double(S.eps))) return false;
    // Candidate normals: the least-squares one and the hull's facet normals most aligned with it
    // (as the degenerate_status oracle measures; the hull from a nested build in double, whose
    // eps is ~1e-9 of ours, so it resolves the slab). Only directions within ~25 degrees of the
    // least-squares normal count: across a needle's cluster the input can be thinner still, but
    // that is not the flat the oracle (or a user) means.
    std::vector<Vec3<double>> dirs{lsq};
    {
      std::vector<double> flat(3 * size_t(S.n));
      for (int32_t i = 0; i < S.n; ++i) { flat[3 * size_t(i)] = q[size_t(i)].x; flat[3 * size_t(i) + 1] = q[size_t(i)].y; flat[3 * size_t(i) + 2] = q[size_t(i)].z; }
      Quickhull<double> inner;
      Options o;
      o.flat_verdict = false;
      const Result r = inner.build(flat.data(), S.n, o);
      std::vector<std::pair<double, size_t>> al;
      for (size_t j = 0; j + 3 < r.planes.size(); j += 4) {
        const double cosang = std::fabs(r.planes[j] * lsq.x + r.planes[j + 1] * lsq.y + r.planes[j + 2] * lsq.z);
        if (cosang >= 0.9) al.emplace_back(-cosang, j);
      }
      const size_t m = std::min<size_t>(al.size(), 64);
      std::partial_sort(al.begin(), al.begin() + m, al.end());
      for (size_t k = 0; k < m; ++k) dirs.push_back({r.planes[al[k].second], r.planes[al[k].second + 1], r.planes[al[k].second + 2]});
    }
    Vec3<double> nrm{0, 0, 0};
    double lo = 0, hi = INFINITY;
    for (Vec3<double> d : dirs) {
      const double len = length(d);
      if (!(len > 0)) continue;
      d = d * (1.0 / len);
      extent(d);
      if (h - l < hi - lo) { nrm = d; lo = l; hi = h; }
    }
    if (!(hi - lo <= 2 * kFlatFailed * double(S.eps))) return false;
    flat_result(R, nrm * (0.5 * (lo + hi)), nrm,
                "all points are coplanar within " + std::to_string((hi - lo) / (2 * double(S.eps))).substr(0, 4) +
                    " epsilon (" + why + ")");
    return true;
  }

  // A `degenerate` result of dimension 2: the input flat about the plane through a with unit
  // normal nrm; outline (and vertex ids) = the 2-D hull of the points projected onto it.
  void flat_result(Result& R, Vec3<double> a, Vec3<double> nrm, std::string msg) {
    Vec3<double> u = std::fabs(nrm.x) < 0.6 ? Vec3<double>{1, 0, 0} : Vec3<double>{0, 1, 0};
    u = cross(nrm, u);
    u = u * (1.0 / length(u));
    R.status = Status::Degenerate;
    R.dimension = 2;
    R.message = std::move(msg);
    R.outline = polygon_2d(S, a, nrm, u);
    R.vertex_ids = R.outline;
    std::sort(R.vertex_ids.begin(), R.vertex_ids.end());
  }

  // Edge convexity judged as the convexity oracle judges it: each face's plane fitted on the
  // unrounded input as the oracles fit it (oracle_plane: Newell, least squares when flatter, a
  // float64 sliver's exactly rounded normal) and its corners' mean; an edge is concave when either face's centroid lies more than eps above the
  // other's plane. validate() measures the working planes, and a thin face's plane is ill
  // conditioned there: a 15-point float32 polygon ring (shrunk from nightly large case 819)
  // came out ok with an edge 10.6 eps concave by the fitted planes, a thin face whose working
  // Newell plane is 129 eps off its fitted one. Such a build fails. Cost O(F + E).
  bool convex_in_input(std::string& msg) {
    if (!in_) return true;
    const InputPoints ip{in_, in_k_, in_ex_};
    const double eps = double(S.eps);
    const size_t nf = size_t(S.ffree.bump);
    std::vector<Vec3<double>> nrm(nf), cen(nf);
    std::vector<uint8_t> have(nf, 0);
    for (int32_t f = 0; f < S.ffree.bump; ++f) {
      if (!S.f_alive[f]) continue;
      double o[4];
      // a float64 sliver's normal from its exactly rounded cross product; a face without area
      // has none (the oracle skips it too)
      if (!oracle_plane(f, o)) continue;
      int32_t k = 0;
      cen[size_t(f)] = mean_about<double>(S, f, k, ip);
      nrm[size_t(f)] = {o[0], o[1], o[2]};
      have[size_t(f)] = k >= 3;
    }
    for (int32_t e = 0; e < S.efree.bump; ++e) {
      const int32_t t = S.e_twin[e];
      if (!S.e_alive[e] || t < e) continue;
      const size_t f = size_t(S.e_face[e]), g = size_t(S.e_face[t]);
      if (!have[f] || !have[g]) continue;
      const double s = std::max(dot(nrm[f], cen[g] - cen[f]), dot(nrm[g], cen[f] - cen[g]));
      if (s > kConcaveFinal * eps) {
        msg = "edge " + std::to_string(e) + " between faces " + std::to_string(f) + " and " + std::to_string(g) + " is concave in their fitted planes on the unrounded input (centroid " + std::to_string(s / eps) + " eps above)";
        return false;
      }
    }
    return true;
  }
  // Flatness judged on the unrounded input, where float32 rounding moved a point by more than a
  // quarter eps (rounding_moved: eps below the input's float32 resolution): validate() bounds a
  // face's bend on the working points, and the planarity oracle measures the input's (fuzz seed
  // 7, float32, 1500 each: 1 `extent` and 3 `absolute` builds ended ok with a face bent past
  // 2 eps there). More than 2 eps off its fitted plane (coplanar_pass.h planar_deviation, the
  // oracle's measure short of its Chebyshev plane) fails the build.
  bool flat_in_input(std::string& msg) {
    if (!rounding_moved()) return true;
    const double eps = judge_eps();
    const InputPoints ip{in_, in_k_, in_ex_};
    for (int32_t f = 0; f < S.ffree.bump; ++f) {
      if (!S.f_alive[f]) continue;
      const double dev = planar_deviation(S, f, eps, ip);
      if (dev > kPlanarFinal * eps) {
        msg = "face " + std::to_string(f) + " is bent " + std::to_string(dev / eps) + " eps off its plane on the unrounded input (eps is below the input's float32 resolution)";
        return false;
      }
    }
    return true;
  }
  // The convexity oracle's concave-edge bound (eps).
  static constexpr double kConcaveFinal = 1.0;

  // Orientation judged on the unrounded input, as the orientation oracle does: the Newell plane
  // of each face's corners (input coordinates, about their centroid) must not have the mean of
  // all hull vertices more than 0.9 eps in front. validate() tests the rounded working
  // coordinates against the initial tetrahedron's centroid; on a sliver quad folded by ~3 eps
  // float rounding flips the orientation, and such a hull came out ok with a face 86 eps inward
  // and points 87 eps outside (fuzz, seed 7, qhull/float32: a 142-point cylinder). Cost O(E).
  bool outward_in_input(std::string& msg) {
    if (!in_) return true;
    const int32_t st = ++S.stamp;
    Vec3<double> c{0, 0, 0};
    int64_t nv = 0;
    for (int32_t e = 0; e < S.efree.bump; ++e) {
      if (!S.e_alive[e] || S.v_mark[S.e_head[e]] == st) continue;
      S.v_mark[S.e_head[e]] = st;
      c = c + input_point(S.e_head[e]);
      ++nv;
    }
    if (nv == 0) return true;
    c = c * (1.0 / double(nv));
    const double tol = 0.9 * double(S.eps);
    for (int32_t f = 0; f < S.ffree.bump; ++f) {
      if (!S.f_alive[f]) continue;
      const int32_t e0 = S.f_edge[f];
      Vec3<double> m{0, 0, 0};
      int32_t k = 0, e = e0;
      do { m = m + input_point(S.e_head[e]); ++k; e = S.e_next[e]; } while (e != e0 && k <= S.ecap);
      m = m * (1.0 / double(k));
      Vec3<double> nn{0, 0, 0}, a = input_point(S.e_head[S.e_prev[e0]]) - m;
      e = e0;
      do {
        const Vec3<double> b = input_point(S.e_head[e]) - m;
        nn = nn + cross(a, b);
        a = b;
        e = S.e_next[e];
      } while (e != e0);
      bool sliver = false;
      if (k == 3) {
        const Vec3<double> a0 = input_point(S.e_head[S.e_prev[e0]]), a1 = input_point(S.e_head[e0]),
                           a2 = input_point(S.e_head[S.e_next[e0]]);
        const double lm = std::max(length2(a1 - a0), std::max(length2(a2 - a1), length2(a0 - a2)));
        // twice the area below 1e-6 of the longest side squared: the double cross product of
        // the corners may be tilted (a needle's or a flat sliver's)
        sliver = !(length2(cross(a1 - a0, a2 - a0)) > 1e-12 * lm * lm);
      }
      if (sliver) {
        // a sliver's normal exactly rounded (as the oracles' exact planes): the double cross
        // products of its corners cancel to a tilted, even flipped, normal. (Exact for every
        // triangle cost 3 ms on a 4400-vertex hull.)
        double t[3][3], x[3];
        e = e0;
        for (int q = 0; q < 3; ++q, e = S.e_next[e]) {
          const Vec3<double> v = input_point(S.e_head[S.e_prev[e]]);
          t[q][0] = v.x; t[q][1] = v.y; t[q][2] = v.z;
        }
        exact::cross_rounded(t[0], t[1], t[2], x);
        Vec3<double> xn{x[0], x[1], x[2]};
        if (scale_by_max(xn) > 0) nn = xn;
      }
      const double len = length(nn);
      if (!(len > 0)) continue;  // zero area: no orientation (the oracle skips it too)
      nn = nn * (1.0 / len);
      if (k > 3) {
        // a polygon bent more than eps: its least-squares plane when flatter, as the oracles refit
        refit_bent(nn, m, double(S.eps), [&](auto fn) {
          int32_t x = e0;
          do { fn(input_point(S.e_head[x])); x = S.e_next[x]; } while (x != e0);
        });
      }
      const double sd = dot(nn, c - m);
      if (sd > tol) {
        msg = "face " + std::to_string(f) + " faces inward on the unrounded input (hull centre " + std::to_string(sd / double(S.eps)) + " eps in front)";
        return false;
      }
    }
    return true;
  }

  // True when the eye lies within eps (Euclidean) of a vertex of a face it can see: f0 and its
  // neighbours (a coincident vertex is a corner of some face the eye is in front of, and the
  // faces around f0's corners are the ones within reach of a point eps from one of them).
  bool coincides_with_vertex(int32_t eye, int32_t f0) {
    // rings of neighbouring corners share vertices: each is looked at once (a fresh v_mark stamp)
    const int32_t st = ++S.stamp;
    return any_ring_vertex(f0, [&](int32_t v) {
      if (S.v_mark[v] == st) return false;
      S.v_mark[v] = st;
      return eye_at_vertex(eye, v);
    });
  }

  // Is the eye within eps (Euclidean) of vertex v? With `exact` only a true duplicate of the
  // original doubles (float32 rounding may merge others).
  bool eye_at_vertex(int32_t eye, int32_t v) const {
    if (v == eye) return true;
    if (S.pd) return same_point(S, v, eye);
    const double e2 = double(S.eps) * double(S.eps);
    return length2(convert<double>(S.p[v]) - convert<double>(S.p[eye])) <= e2;
  }

  // The same for the vertices of the horizon just built: a wide visible region reaches corners
  // beyond the rings around f0, and an eye on one of them would fan a zero-length edge (fuzz
  // seed 8, talk/float64, case 7081: a duplicate of a cylinder's cap corner 50 was the eye of a
  // 30-edge horizon through 50 and ended an "ok" hull with two vertices at one point).
  bool eye_on_horizon(int32_t eye) const {
    for (int32_t k = 0; k < S.nhz; ++k)
      if (eye_at_vertex(eye, S.hz_a[k])) return true;
    return false;
  }

  // True when q lies within r of a corner of face f or of a face around one of its corners (the
  // corners a point outside f's extended plane can be close to).
  bool near_vertex(Vec3<double> q, int32_t f, double r) {
    const double r2 = r * r;
    return any_ring_vertex(f, [&](int32_t v) { return length2(convert<double>(S.p[v]) - q) <= r2; });
  }

  // True when fn(v) holds for a vertex of some face around one of f's corners (f is in every
  // such ring, so its own corners are among them). Rings of neighbouring corners share faces:
  // each face is looked at once (a fresh stamp in f_visit, which only the horizon search uses).
  template <class Fn>
  bool any_ring_vertex(int32_t f, Fn fn) {
    const int32_t st = ++S.stamp;
    const int32_t e0 = S.f_edge[f];
    int32_t e = e0, guard = 0;
    do {
      int32_t x = e, g2 = 0;
      do {
        const int32_t g = S.e_face[x];
        if (S.f_visit[g] != st) {
          S.f_visit[g] = st;
          const int32_t ge0 = S.f_edge[g];
          int32_t y = ge0, g3 = 0;
          do {
            if (fn(S.e_head[y])) return true;
            y = S.e_next[y];
          } while (y != ge0 && ++g3 <= S.ecap);
        }
        x = S.e_twin[S.e_next[x]];
      } while (x != e && ++g2 <= S.ecap);
      e = S.e_next[e];
    } while (e != e0 && ++guard <= S.ecap);
    return false;
  }

  // Face f's plane as the containment oracle measures points against it (oracles/containment.py
  // output_planes): fitted as the oracles fit planes (coplanar_pass.h fit_plane: Newell, least
  // squares for a polygon bent past eps when flatter) on the unrounded input, moved out to the
  // face's highest corner by at most 2 eps. The reported plane (output_plane) keeps Newell's
  // normal on the working coordinates; on a bent polygon the two differ by a tilt, and points
  // this pass let stay within 2 eps of it measured 2.00-2.92 eps for the oracle (fuzz seed 8,
  // talk/float32, 20000 cases: 9 "ok" hulls with such points).
  static constexpr double kOracleReinsert = 1.9, kOracleMinExtent = 32;
  // exact containment beyond the all-pairs bound: faces near one point tested exactly, at most
  static constexpr size_t kExactNear = 64;
  // Returns false when the face has no area to fit (o is then its output_plane).
  bool oracle_plane(int32_t f, double o[4]) {
    const double eps = double(S.eps);
    const InputPoints ip{in_, in_k_, in_ex_};
    auto work = [&](int32_t v) { return convert<double>(S.p[v]); };
    const int32_t e0 = S.f_edge[f];
    if (sizeof(T) == 4 && in_ && S.e_next[S.e_next[S.e_next[e0]]] == e0) {
      // a triangle (most faces of a big hull): its three input corners read once (random reads
      // into the input were ~12% of a 1e5-point sphere's build when fit_plane read them thrice)
      const Vec3<double> a = ip(S.e_head[e0]), b = ip(S.e_head[S.e_next[e0]]), q = ip(S.e_head[S.e_prev[e0]]);
      Vec3<double> n = triangle_normal(a, b, q);
      const double l = length(n);
      if (!(l > 0)) { output_plane(S, f, o); return false; }
      n = n * (1.0 / l);
      const double d0 = dot(n, (a + b + q) * (1.0 / 3.0));
      const double d = std::max(dot(n, a), std::max(dot(n, b), dot(n, q)));
      o[0] = n.x; o[1] = n.y; o[2] = n.z; o[3] = std::min(std::max(d, d0), d0 + 2 * eps);
      return true;
    }
    Vec3<double> n, c;
    const bool ok = in_ ? fit_plane(S, f, eps, ip, n, c) : fit_plane(S, f, eps, work, n, c);
    if (!ok) { output_plane(S, f, o); return false; }
    // A float64 sliver whose double Newell sum or cross product is mostly cancellation (newell.h
    // plane_ill_conditioned; the oracles take exact planes for triangles): the exactly rounded
    // normal of the working (= rescaled input) coordinates. A float32 build's eps is ~2^29
    // double ulps: the double fit is accurate enough there.
    Vec3<double> x;
    if (sliver_normal(S, f, S.face_size(f), c, 2 * double(S.f_area[f]), x) > 0) n = x * (1.0 / length(x));
    const double d0 = dot(n, c);
    const double d = in_ ? highest_corner(S, f, n, d0, ip) : highest_corner(S, f, n, d0, work);
    o[0] = n.x; o[1] = n.y; o[2] = n.z; o[3] = std::min(d, d0 + 2 * eps);
    return true;
  }

  // The planes a point moved by rounding is judged against (containment_pass): P1 (oracle_plane),
  // with a triangle's normal from the exactly rounded cross product of its unrounded corners,
  // as the oracles' exact planes: where eps is far below float32 rounding, a sliver's double
  // cross product is mostly cancellation (a 1767-point float32 sphere with `absolute`: a point
  // 1.7e12 eps "above" one) -- oracle_plane keeps the double one for float32, whose own eps is
  // ~2^29 double ulps. d is the highest corner's offset.
  void unrounded_planes(const std::vector<int32_t>& faces, const std::vector<double>* P1,
                        std::vector<uint8_t>& fitted, std::vector<double>* X) {
    for (int j = 0; j < 4; ++j) X[j] = P1[j];
    for (size_t k = 0; k < faces.size(); ++k) {
      const int32_t e0 = S.f_edge[faces[k]];
      if (S.e_next[S.e_next[S.e_next[e0]]] != e0) continue;
      const Vec3<double> A = input_point(S.e_head[e0]), B = input_point(S.e_head[S.e_next[e0]]),
                         C = input_point(S.e_head[S.e_prev[e0]]);
      const double a[3] = {A.x, A.y, A.z}, b[3] = {B.x, B.y, B.z}, c[3] = {C.x, C.y, C.z};
      double nn[3];
      exact::cross_rounded(a, b, c, nn);
      Vec3<double> n{nn[0], nn[1], nn[2]};
      const double l = length(n);
      if (!(l > 0) || !std::isfinite(l)) { fitted[k] = 0; continue; }
      n = n * (1.0 / l);
      X[0][k] = n.x; X[1][k] = n.y; X[2][k] = n.z;
      X[3][k] = std::max(dot(n, A), std::max(dot(n, B), dot(n, C)));
    }
  }

  // Checks input points against the output planes (double, n . x <= d + eps; for re-insertion
  // also against the oracle's, oracle_plane, see below). Small inputs (n x faces <= 2^24 plane
  // tests): every point against every plane. Large ones: every point the prefilter kept (the
  // others lie 4 eps inside a polytope whose corners are input points this pass checks, so at
  // least 3 eps inside every plane) by a walk on the polar dual (walk.h); on a hull too thin for
  // that, the points a repair deleted as vertices and a sample. Returns 0 when all are inside,
  // the number re-inserted when `reinsert` and some were more than eps outside, -1 with `msg`
  // when a point is more than 2 eps outside and may not be re-inserted (or cannot be).
  int32_t containment_pass(bool reinsert, std::string& msg) {
    // planted bugs must stay observable by the oracles (and their baselines are built without
    // the pass too, Options::safety_nets); `exact` decides containment by orient3d
    if (!S.safety_nets) return 0;
    if (S.exact) return exact_containment_pass(reinsert, msg);
    std::vector<int32_t> faces;
    // two plane sets, one array per coefficient: the output planes (P[0]) and the planes the
    // containment oracle measures (P[1], oracle_plane)
    std::vector<double> P[2][4];
    std::vector<uint8_t> fitted;  // oracle_plane fitted the face (it has area on the input)
    std::vector<double> X[4];     // unrounded_planes, built when a point moved by rounding is met
    int32_t live = 0;
    for (int32_t f = 0; f < S.ffree.bump; ++f) live += S.f_alive[f] != 0;
    faces.reserve(size_t(live));
    fitted.reserve(size_t(live));
    for (auto& set : P)
      for (auto& a : set) a.reserve(size_t(live));
    for (int32_t f = 0; f < S.ffree.bump; ++f) {
      if (!S.f_alive[f]) continue;
      double o[4], w[4];
      output_plane(S, f, o);
      fitted.push_back(oracle_plane(f, w) ? 1 : 0);
      faces.push_back(f);
      for (int j = 0; j < 4; ++j) { P[0][j].push_back(o[j]); P[1][j].push_back(w[j]); }
    }
    const int32_t st = ++S.stamp;
    for (int32_t e = 0; e < S.efree.bump; ++e)
      if (S.e_alive[e]) S.v_mark[S.e_head[e]] = st;
    const double eps = double(S.eps);
    // Not on a hull a few eps across (diagonal below kOracleMinExtent eps): every plane fit
    // of its faces is a choice within the tolerance there, and re-inserting by one of them
    // turned five clean small spheres (4.5 eps across) into failed builds.
    const bool by_oracle = reinsert && S.diag > kOracleMinExtent * eps;
    // Work bound for testing every pair: 2^24 plane tests per pass (a 1e5 sphere has 2e5 faces).
    const int64_t budget = int64_t(1) << 24, nf = int64_t(faces.size());
    const bool all = int64_t(S.n) * nf <= budget;
    const bool walk = !all && init_walks(faces, P, by_oracle);
    // Without the walk, beyond the bound: the repair-deleted points (the usual suspects) and an
    // even sample of all points, one in `stride`, at an offset that moves each pass: a gross
    // loss in the main loop (seen: a 20k-point float32 cone 0.004 across, ok with 93% of its
    // points up to 8e4 eps outside, which no repair-deleted point showed) is caught in the first
    // pass and its points go back into the loop. 2^19 tests for the sample.
    int64_t stride = 1, offset = 0;
    if (!all && !walk) {
      ++S.count.contain_partial;
      int64_t cand = 0;
      for (int32_t i = 0; i < S.n; ++i) cand += S.v_readded[i] && S.v_mark[i] != st;
      if (cand * nf > budget) return 0;  // beyond the bound: the oracles measure it instead
      const int64_t sample = std::max<int64_t>(1, (int64_t(1) << 19) / std::max<int64_t>(nf, 1));
      stride = std::max<int64_t>(1, (int64_t(S.n) + sample - 1) / sample);
      offset = (containment_passes_ * 7919) % stride;  // a prime step: other points each pass
    }
    ++containment_passes_;
    const size_t nfaces = faces.size();
    // the largest height over one plane set, every plane (a max reduction the compiler
    // vectorises), for `all`
    auto highest = [&](const std::vector<double>* A, const Vec3<double>& q) {
      const double* __restrict ax = A[0].data();
      const double* __restrict ay = A[1].data();
      const double* __restrict az = A[2].data();
      const double* __restrict aw = A[3].data();
      // four running maxima: independent chains the CPU overlaps (a max reduction in double
      // is not vectorised without -ffast-math)
      double m4[4] = {-INFINITY, -INFINITY, -INFINITY, -INFINITY};
      double top = -INFINITY;
      size_t k = 0;
      for (; k + 4 <= nfaces; k += 4)
        for (int j = 0; j < 4; ++j) {
          const double d = ax[k + j] * q.x + ay[k + j] * q.y + az[k + j] * q.z - aw[k + j];
          m4[j] = d > m4[j] ? d : m4[j];
        }
      for (; k < nfaces; ++k) {
        const double d = ax[k] * q.x + ay[k] * q.y + az[k] * q.z - aw[k];
        top = d > top ? d : top;
      }
      for (int j = 0; j < 4; ++j) top = m4[j] > top ? m4[j] : top;
      return top;
    };
    // Large hulls re-insert from 2 eps above an output plane, not eps, and from 2 eps above an
    // oracle plane, not kOracleReinsert: each round of the loop costs a pass over the whole hull,
    // and a 94k-point ring had 5675 points between, whose re-insertion took ten rounds (2x the
    // build) for a hull no closer (1.93 eps after, 1.87 before); a 1e5 sphere, one point 1.91 eps
    // above an oracle plane (1.2x the build).
    const double lift = walk ? 2 * eps : eps;
    int32_t added = 0;
    // One point: 0 inside (or left as it is), 1 re-inserted, -1 failed (msg).
    auto check_one = [&](int32_t i, const Vec3<double>& q, int32_t hint) -> int {
      // Outside: more than eps above an output plane (the fat-plane rule), or more than
      // kOracleReinsert eps above a plane the oracle measures by. Re-inserting on the second
      // measure alone from eps up re-inserted points the output planes keep inside, and those
      // rounds left more coplanar edges than they removed points near 2 eps (fuzz seed 7,
      // talk/float32: 5 more such hulls, none fewer outside).
      // The final check (!reinsert) keeps to the output planes: the oracle refines a point above
      // its plane against the polygon itself, which this pass does only at corners (near_vertex),
      // so a plane value alone can overstate (measured: no change in the campaigns' counts).
      int32_t bf = 0;
      int set = 0;
      double best = -INFINITY;
      if (walk) {
        const double x[3] = {q.x, q.y, q.z};
        int32_t k0, k1 = -1;
        double out_plane = walk_[0].height(x, lift, k0, hint);
        double out_oracle = by_oracle ? walk_[1].height(x, lift, k1, k0 >= 0 ? k0 : hint) : -INFINITY;
        if (!(out_plane > lift) && !(out_oracle > lift)) return 0;
        // outside: the exact heights (a bound decided only the cut-off)
        out_plane = walk_[0].height(x, -INFINITY, k0, k0);
        if (by_oracle) out_oracle = walk_[1].height(x, -INFINITY, k1, k1);
        set = out_oracle > out_plane ? 1 : 0;
        best = set ? out_oracle : out_plane;
        bf = set ? k1 : k0;
      } else {
        const double out_plane = highest(P[0], q), out_oracle = by_oracle ? highest(P[1], q) : -INFINITY;
        if (!(out_plane > eps) && !(out_oracle > kOracleReinsert * eps)) return 0;
        set = out_oracle > out_plane ? 1 : 0;
        for (size_t k = 0; k < nfaces; ++k) {
          const double d = P[set][0][k] * q.x + P[set][1][k] * q.y + P[set][2][k] * q.z - P[set][3][k];
          if (d > best) { best = d; bf = int32_t(k); }
        }
      }
      // float64: a height within rounding of 2 eps (the bound every verdict below compares
      // with) is settled by accurate_height, over every plane that could reach it (the walk: the
      // plane it ended on). float32's eps is ~2^29 double ulps: never near enough.
      if (sizeof(T) == 8 && bf >= 0) {
        const double band = height_rounding(q, P[set][3][size_t(bf)]);
        if (std::fabs(best - 2 * eps) <= band) {
          auto settle = [&](size_t k, double d) {
            const double o[4] = {P[set][0][k], P[set][1][k], P[set][2][k], P[set][3][k]};
            const double h = accurate_height(faces[k], o, q);
            return std::isnan(h) ? d : h;
          };
          if (walk) {
            best = settle(size_t(bf), best);
          } else {
            double top = -INFINITY;
            for (size_t k = 0; k < nfaces; ++k) {
              double d = P[set][0][k] * q.x + P[set][1][k] * q.y + P[set][2][k] * q.z - P[set][3][k];
              if (d >= 2 * eps - band) d = settle(k, d);
              if (d > top) { top = d; bf = int32_t(k); }
            }
            best = top;
          }
        }
      }
      // absorbed by a thick face (coplanar_pass.h): re-inserting it would recreate the gray zone
      if (reinsert && !absorbed_.empty() && absorbed_[size_t(i)] && best <= thick_outside_ * eps) return 0;
      // outside the extended plane but next to a corner (a cluster at a vertex): within eps of
      // the hull's surface, which is what containment means (the oracles judge the same way)
      if (near_vertex(q, faces[size_t(bf)], reinsert ? eps : 2 * eps)) return 0;
      // Re-inserted once already and outside again, within the final bound: on the hull. On hulls
      // a few eps thick the point's fan merges straight back (its edges are coplanar with every
      // neighbour), a repair deletes it again, and re-inserting it each round only repeats that
      // (fuzz: an 18-point float32 lens cycled three such points 1.0-1.6 eps out until the
      // iteration limit). Within kThickOutside eps (the bound thick faces absorb points to, with
      // room below the oracles' 2 eps for their recomputation from the unrounded input) it stays
      // as it is, like an absorbed point; farther out it is re-inserted again.
      // Large hulls (walk): within the final bound, as each round of the loop costs a pass over
      // the whole hull (a 99k-point torus cycled three points 1.91-1.96 eps above oracle planes
      // for all ten rounds, 3x its build).
      if (reinsert && !reinserted_.empty() && reinserted_[size_t(i)] && best <= (walk ? 2.0 : kThickOutside) * eps) return 0;
      // the final check's verdict on a point left where it is: inside within 2 eps, else failed
      auto judge = [&](const char* note) -> int {
        if (best <= 2 * eps) return 0;
        msg = "point " + std::to_string(i) + " lies " + std::to_string(best / eps) + " eps outside face " + std::to_string(faces[size_t(bf)]) + note;
        return -1;
      };
      if (!reinsert) return judge("");
      // no room for one more record: the point stays where it is, judged as the final check
      // judges (a blob a few eps across re-inserted 70 of its 164 points round after round,
      // fuzz seed 10, talk/float32, and ended "conflict buffer full")
      if (!S.force_conflict(faces[size_t(bf)], i, T(best))) return judge(" (no room to re-insert it)");
      S.v_mark[i] = st;  // once per pass
      if (reinserted_.empty()) reinserted_.assign(size_t(S.n), 0);
      // from the third time on, beyond the final check's 2 eps: the loop deleted it again, and
      // no optional merge may do that once more (merge.h connect_edges; the build would fail
      // with it outside). The first time most such points end inside, and the protection leaves
      // coplanar edges where the merges it refuses were harmless, so it waits (fuzz: from the
      // second time on, 7 of 6950 talk/float32 builds that ended clean got coplanar edges).
      if (reinserted_[size_t(i)] >= kProtectAfter && best > 2 * eps) S.v_readded[i] = State<T>::kReinserted;
      if (reinserted_[size_t(i)] < 255) ++reinserted_[size_t(i)];
      return 1;
    };
    // A point float32 rounding moved more than a quarter eps (measured_point took the working
    // point: re-inserting it cannot bring the input's inside) and that stays where it is, is
    // judged by its unrounded position too, as the containment oracle judges it: against the
    // planes fitted on the unrounded corners (unrounded_planes; a face with no area there has
    // none), away from a corner. When the pass re-inserts nothing (the build would end ok) and
    // such a point is more than 2 eps outside, the build fails: eps is then below the input's
    // float32 resolution (`extent` or `absolute` far off the origin), and an ok hull would keep
    // a point outside (fuzz seed 7, float32, 1500 each: 4 `extent` and 2 `absolute` builds
    // ended ok with points 2-46 eps out). Not on a walk (large hulls), whose inner-ball test
    // allows a quarter eps.
    std::string unrounded_msg;
    auto check = [&](int32_t i, int32_t hint) -> int {
      const Vec3<double> q = measured_point(i);
      const int r = check_one(i, q, hint);
      if (r != 0 || !in_ || walk || !unrounded_msg.empty()) return r;
      const Vec3<double> qi = input_point(i);
      if (qi.x == q.x && qi.y == q.y && qi.z == q.z) return r;  // measured_point took the input
      if (X[0].empty()) unrounded_planes(faces, P[1], fitted, X);
      double hi = -INFINITY;
      int32_t ki = -1;
      for (size_t k = 0; k < nfaces; ++k) {
        if (!fitted[k]) continue;
        const double d = X[0][k] * qi.x + X[1][k] * qi.y + X[2][k] * qi.z - X[3][k];
        if (d > hi) { hi = d; ki = int32_t(k); }
      }
      const double je = judge_eps();
      if (ki >= 0 && hi > 2 * je && !near_vertex(qi, faces[size_t(ki)], 2 * je))
        unrounded_msg = "point " + std::to_string(i) + " lies " + std::to_string(hi / je) + " eps outside face " + std::to_string(faces[size_t(ki)]) + " by its unrounded coordinates (float32 rounding moved it " + std::to_string(length(qi - q) / je) + " eps: eps is below the input's float32 resolution)";
      return r;
    };
    bool failed = false;
    if (walk) {
      // the rounded point first, its ball test allowing for the input point's distance (<= 0.25
      // eps per coordinate, check): most of a full input is decided without reading the input
      const double near = lift - 0.44 * eps;
      auto one = [&](int32_t i, int32_t hint) {
        const double x[3] = {double(S.p[i].x), double(S.p[i].y), double(S.p[i].z)};
        ++S.count.contain_tested;
        if (walk_[0].in_ball(x, near) && (!by_oracle || walk_[1].in_ball(x, near))) return true;
        ++S.count.contain_walked;
        const int r = check(i, hint);
        if (r < 0) { failed = true; return false; }
        added += r;
        return true;
      };
      // First the points the faces keep as coplanar records (within eps of the face's plane),
      // each walked from its face: on a dense surface most points that can be outside are these,
      // and a cube-map cell can hold dozens of thin faces (a 9779-face prism: 10 steps a walk
      // from the map, 1/3 of its build; it also makes a walk that would stop on a face with
      // thousands of edges, a flat hull's cap, rare). The stamp keeps the second scan from repeating them.
      // Gathered first: a re-insertion adds a record, which may compact the segments.
      std::vector<std::pair<int32_t, int32_t>> recorded;
      for (size_t k = 0; k < nfaces; ++k) {
        const int32_t f = faces[k];
        const typename State<T>::Rec* r = S.seg + S.f_seg[f];
        for (int32_t j = 0; j < S.f_cnt[f]; ++j) {
          const int32_t i = r[j].i;
          if (S.v_mark[i] == st) continue;
          S.v_mark[i] = st;
          recorded.emplace_back(i, int32_t(k));
        }
      }
      for (size_t j = 0; j < recorded.size() && !failed; ++j) one(recorded[j].first, recorded[j].second);
      if (!failed)
        prefilter_scan(S, &pre_, [&](int32_t i) { return S.v_mark[i] == st || one(i, -1); });
    } else {
      int64_t next_sample = offset;
      for (int32_t i = 0; i < S.n && !failed; ++i) {
        const bool sampled = i == next_sample;
        if (sampled) next_sample += stride;
        if (S.v_mark[i] == st || (!all && !S.v_readded[i] && !sampled)) continue;
        ++S.count.contain_tested;
        const int r = check(i, -1);
        if (r < 0) failed = true;
        else added += r;
      }
    }
    if (failed) return -1;
    if (added == 0 && !unrounded_msg.empty()) { msg = unrounded_msg; return -1; }
    S.count.contain_reinserted += added;
    S.drop_other_records([this](int32_t f, int32_t i, T& d) { return outside(S, f, i, d); });
    return added;
  }

  // The dual walks for containment_pass: the face graph of `faces` and one walk per plane set
  // (the second only with by_oracle), about the mean of the hull's vertices. False when a plane
  // does not have that point strictly below it.
  bool init_walks(const std::vector<int32_t>& faces, const std::vector<double> (*P)[4], bool by_oracle) {
    const int32_t nf = int32_t(faces.size());
    std::vector<int32_t> kof(size_t(S.ffree.bump), -1);
    for (int32_t k = 0; k < nf; ++k) kof[size_t(faces[size_t(k)])] = k;
    graph_.clear(nf);
    // adjacency by one linear pass over the edges (a counting sort by face): a walk around each
    // face's loop reads the edge arrays at random, 2/3 of the graph's cost on a 1e5 sphere
    double c[3] = {0, 0, 0}, lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    int64_t nv = 0;
    for (int32_t e = 0; e < S.efree.bump; ++e) {
      if (!S.e_alive[e]) continue;
      const int32_t k = kof[size_t(S.e_face[e])];
      if (k < 0) return false;  // an edge of a dead face: not a hull to walk on
      ++graph_.off[size_t(k) + 1];
      // each vertex once per edge it heads: the mean weights a vertex by its degree, which
      // keeps it inside all the same
      const Vec3<double> v = convert<double>(S.p[S.e_head[e]]);
      c[0] += v.x; c[1] += v.y; c[2] += v.z;
      lo[0] = std::min(lo[0], v.x); lo[1] = std::min(lo[1], v.y); lo[2] = std::min(lo[2], v.z);
      hi[0] = std::max(hi[0], v.x); hi[1] = std::max(hi[1], v.y); hi[2] = std::max(hi[2], v.z);
      ++nv;
    }
    for (int32_t k = 0; k < nf; ++k) graph_.off[size_t(k) + 1] += graph_.off[size_t(k)];
    graph_.adj.resize(size_t(graph_.off[size_t(nf)]));
    std::vector<int32_t> fill(graph_.off.begin(), graph_.off.end() - 1);
    for (int32_t e = 0; e < S.efree.bump; ++e) {
      if (!S.e_alive[e]) continue;
      const int32_t m = kof[size_t(S.e_face[S.e_twin[e]])];
      if (m < 0) return false;
      graph_.adj[size_t(fill[size_t(kof[size_t(S.e_face[e])])]++)] = m;
    }
    if (nv == 0) return false;
    graph_.build_grid(nf, lo, hi, [&](int32_t k, double x[3]) {
      const Vec3<double> v = convert<double>(S.f_c[faces[size_t(k)]]);
      x[0] = v.x; x[1] = v.y; x[2] = v.z;
    });
    for (int k = 0; k < 3; ++k) c[k] /= double(nv);
    double ext[3];
    for (int k = 0; k < 3; ++k) ext[k] = std::max(hi[k] - c[k], c[k] - lo[k]);
    for (int s = 0; s < (by_oracle ? 2 : 1); ++s) {
      const double* planes[4] = {P[s][0].data(), P[s][1].data(), P[s][2].data(), P[s][3].data()};
      if (!walk_[s].init(planes, nf, graph_, c, ext, s ? &walk_[0] : nullptr)) return false;
    }
    return true;
  }

  // `exact`: a point strictly above the plane of some face (exact orient3d against its reference
  // triangle) is outside the convex hull. The loop can still lose one when its repairs move
  // conflict points to faces outside the work list (fuzz: lattice and clustered inputs came out
  // ok with whole clusters outside); such a point goes back as a conflict point of that face and
  // the loop resumes, as in the fat-plane pass above, and if it is still outside after the last
  // round the build fails. Every pair up to 2^24 plane tests (most decided by the filter).
  int32_t exact_containment_pass(bool reinsert, std::string& msg) {
    std::vector<int32_t> faces;
    for (int32_t f = 0; f < S.ffree.bump; ++f)
      if (S.f_alive[f]) faces.push_back(f);
    const int64_t budget = int64_t(1) << 24;
    // Beyond the bound, the walk (walk.h) over the double output planes names the faces a point
    // is within `near` of or above, and orient3d decides on those only. `near` is some 500x the
    // rounding of those planes (normals from exactly rounded cross products, working
    // coordinates below 1 in magnitude: height errors below 2e-15), and no more: near the apex
    // of a 17k-point cone_disk thousands of sliver faces are within 1e-9 (50M exact tests).
    const bool walk = int64_t(S.n) * int64_t(faces.size()) > budget;
    std::vector<double> P[2][4];
    if (walk) {
      for (auto& a : P[0]) a.reserve(faces.size());
      for (int32_t f : faces) {
        double o[4];
        output_plane(S, f, o);
        for (int j = 0; j < 4; ++j) P[0][j].push_back(o[j]);
      }
      if (!init_walks(faces, P, false)) {
        ++S.count.contain_partial;
        return 0;
      }
    }
    const double near = -1e-12;
    std::vector<int32_t> cand;
    bool partial = false;
    const int32_t st = ++S.stamp;
    for (int32_t e = 0; e < S.efree.bump; ++e)
      if (S.e_alive[e]) S.v_mark[S.e_head[e]] = st;
    int32_t added = 0;
    for (int32_t i = 0; i < S.n; ++i) {
      if (S.v_mark[i] == st) continue;
      ++S.count.contain_tested;
      int32_t bf = -1;
      if (walk) {
        const double x[3] = {S.pd[3 * size_t(i)], S.pd[3 * size_t(i) + 1], S.pd[3 * size_t(i) + 2]};
        if (walk_[0].in_ball(x, near)) continue;
        ++S.count.contain_walked;
        // a point near many faces at once (the apex of a thin cone) gets its first kExactNear
        // tested, and the pass counts as partial
        if (!walk_[0].faces_above(x, near, kExactNear, cand)) partial = true;
        for (int32_t k : cand)
          if (exact_side(S, faces[size_t(k)], i) > 0) { bf = faces[size_t(k)]; break; }
      } else {
        for (int32_t f : faces)
          if (exact_side(S, f, i) > 0) { bf = f; break; }
      }
      if (bf < 0) continue;
      if (!reinsert) {
        msg = "point " + std::to_string(i) + " lies outside face " + std::to_string(bf) + " (exact)";
        return -1;
      }
      T d = S.dist(bf, i);
      if (!(d > T(0))) d = T(0);
      if (!S.force_conflict(bf, i, d)) {
        msg = "point " + std::to_string(i) + " lies outside face " + std::to_string(bf) + " (exact; no room to re-insert it)";
        return -1;
      }
      S.v_mark[i] = st;
      ++added;
    }
    S.count.contain_partial += partial;
    S.count.contain_reinserted += added;
    S.drop_other_records([this](int32_t f, int32_t i, T& d) { return outside(S, f, i, d); });
    return added;
  }

  // Extreme points along 13 directions: axes, face diagonals, space diagonals; the lowest index
  // on ties. Blocks of points: per direction a branch-free (vectorised) min and max over the
  // block, and only a block that beats the best so far is scanned for the index -- for most
  // inputs that is a handful of blocks. Values in working precision: the axis extremes are exact,
  // a diagonal extreme off by a rounding is still an input point, all the filter needs.
  struct Extremes13 {
    int32_t lo[13], hi[13];
  };
  static T dir_value(const Vec3<T>& q, int k) { return dir13(q.x, q.y, q.z, k); }
  Extremes13 find_extremes() const {
    Extremes13 xt;
    T vlo[13], vhi[13];
    for (int k = 0; k < 13; ++k) { xt.lo[k] = xt.hi[k] = 0; vlo[k] = vhi[k] = dir_value(S.p[0], k); }
    constexpr int32_t kBlock = 512;
    alignas(16) T bx[kBlock], by[kBlock], bz[kBlock];
    T bl[13], bh[13];
    for (int32_t i0 = 0; i0 < S.n; i0 += kBlock) {
      const int32_t m = std::min(kBlock, S.n - i0);
      for (int32_t j = 0; j < m; ++j) { bx[j] = S.p[i0 + j].x; by[j] = S.p[i0 + j].y; bz[j] = S.p[i0 + j].z; }
      block_extremes13(bx, by, bz, m, bl, bh);
      for (int k = 0; k < 13; ++k) {
        // the block beats the best so far: find the first point that attains its value
        if (bl[k] < vlo[k]) {
          for (int32_t j = 0; j < m; ++j)
            if (dir_value(S.p[i0 + j], k) == bl[k]) { vlo[k] = bl[k]; xt.lo[k] = i0 + j; break; }
        }
        if (bh[k] > vhi[k]) {
          for (int32_t j = 0; j < m; ++j)
            if (dir_value(S.p[i0 + j], k) == bh[k]) { vhi[k] = bh[k]; xt.hi[k] = i0 + j; break; }
        }
      }
    }
    return xt;
  }

  // The hull of the 13 directions' extreme points (a nested build of <= 26 points), its planes
  // with a margin of 4 eps for the Akl-Toussaint throw-away (initial.h), and a ball inside them.
  void make_prefilter(Prefilter& pre, const Extremes13& xt) {
    for (int k = 0; k < 3; ++k) { pre.ext[2 * k] = xt.lo[k]; pre.ext[2 * k + 1] = xt.hi[k]; }
    std::vector<int32_t> ids(xt.lo, xt.lo + 13);
    ids.insert(ids.end(), xt.hi, xt.hi + 13);
    std::sort(ids.begin(), ids.end());
    ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
    std::vector<double> q;
    double c[3] = {0, 0, 0};
    for (int32_t i : ids) {
      const double v[3] = {double(S.p[i].x), double(S.p[i].y), double(S.p[i].z)};
      for (int k = 0; k < 3; ++k) { q.push_back(v[k]); c[k] += v[k] / double(ids.size()); }
    }
    Quickhull<double> inner;
    Options o;
    const Result r = inner.build(q.data(), int32_t(ids.size()), o);
    if (r.status != Status::Ok) return;
    pre.planes = r.planes;
    pre.margin = 4.0 * double(S.eps);
    // the centroid of the extreme points is inside their hull; the ball's radius is its distance
    // to the nearest plane shrunk by the margin (<= 0: no ball, every point meets the planes)
    double rad = INFINITY;
    for (size_t j = 0; j + 3 < pre.planes.size(); j += 4) {
      const double* pl = &pre.planes[j];
      rad = std::min(rad, pl[3] - pre.margin - (pl[0] * c[0] + pl[1] * c[1] + pl[2] * c[2]));
    }
    for (int k = 0; k < 3; ++k) pre.center[k] = c[k];
    pre.radius = rad > 0 ? rad : 0;
  }

  void record(Result& R, int64_t it, int32_t eye, int64_t m0, int64_t r0, bool ok, const std::string& m) {
    TraceEntry t;
    t.iteration = int32_t(it);
    t.eye = eye;
    t.new_faces = S.nhz;
    t.merges = S.count.merges - m0;
    t.repairs = S.count.repairs_edge + S.count.repairs_triangle - r0;
    t.horizon.assign(S.hz_a, S.hz_a + S.nhz);
    t.valid = ok;
    t.message = m;
    R.trace.push_back(std::move(t));
  }

  // One Quickhull iteration (the talk's AddVertex: BuildHorizon, BuildNewFaces, MergeFaces,
  // ResolveOrphans).
  // Adds the eye over the horizon build_horizon left in S.
  bool add_point(int32_t eye, std::string& msg) {
    // orphans: the visible faces' conflict points (not the eye, it becomes a vertex)
    S.norph = 0;
    for (int32_t k = 0; k < S.nvis; ++k) S.dump_visible(S.vis[k], eye);
    // delete visible faces and their edges (horizon edges were recorded by their endpoints/twins)
    for (int32_t k = 0; k < S.nvis; ++k) {
      const int32_t f = S.vis[k];
      int32_t e = S.f_edge[f];
      const int32_t e0 = e;
      int32_t guard = 0;
      do { const int32_t nx = S.e_next[e]; S.free_edge(e); e = nx; } while (e != e0 && ++guard <= S.ecap);
      S.f_alive[f] = 0;
      S.ffree.release(f);
    }
    // new faces (a, b, eye) for each horizon edge a -> b, glued to the horizon and to each other
    ++S.wstamp;
    S.nwork = 0;
    int32_t first_e2 = -1, prev_e1 = -1;
    for (int32_t k = 0; k < S.nhz; ++k) {
      const int32_t a = S.hz_a[k], b = S.hz_b[k];
      const int32_t f = make_triangle(S, a, b, eye);
      if (f < 0) { msg = "pool exhausted"; return false; }
      const int32_t e0 = S.f_edge[f], e1 = S.e_next[e0], e2 = S.e_next[e1];
      S.e_twin[e0] = S.hz_t[k];
      S.e_twin[S.hz_t[k]] = e0;
      if (prev_e1 >= 0) { S.e_twin[prev_e1] = e2; S.e_twin[e2] = prev_e1; } else first_e2 = e2;
      prev_e1 = e1;
      compute_plane(S, f);
      S.add_work(f);
    }
    S.e_twin[prev_e1] = first_e2;
    S.e_twin[first_e2] = prev_e1;
    merge_faces(S);
    if (S.error) { msg = S.error; return false; }
    for (int32_t k = 0; k < S.nwork; ++k)
      if (S.mutant != kSkipValidate && !face_shape_ok(S, S.work[k], msg, kPlanarIteration)) return false;
    // The faces just outside the horizon are candidates too. With exact arithmetic an orphan that
    // is above no new face is inside the new hull, but with fat planes on nearly coplanar faces
    // it can be within eps of every new face yet several eps above an old neighbour; dropping it
    // would leave it outside the final hull.
    const int32_t nprimary = S.nwork;
    for (int32_t k = 0; k < S.nhz; ++k) {
      const int32_t t = S.hz_t[k];
      if (S.e_alive[t] && S.f_alive[S.e_face[t]]) S.add_work(S.e_face[t]);
    }
    // resolve orphans against the faces created or changed in this iteration
    if (S.mutant == kDropOrphans) S.norph = 0;
    resolve_orphans(S, S.work, S.nwork, nprimary);
    if (S.error) { msg = S.error; return false; }
    return true;
  }

  void emit(Result& R, int ex) {
    const double up = std::ldexp(1.0, ex);
    std::vector<int32_t> fmap(S.ffree.bump, -1), emap(S.efree.bump, -1);
    int32_t F = 0, E = 0;
    for (int32_t f = 0; f < S.ffree.bump; ++f) {
      if (!S.f_alive[f]) continue;
      fmap[f] = F++;
      int32_t e = S.f_edge[f];
      do { emap[e] = E++; e = S.e_next[e]; } while (e != S.f_edge[f]);
    }
    R.edge_tail.resize(E); R.edge_twin.resize(E); R.edge_next.resize(E); R.edge_prev.resize(E); R.edge_face.resize(E);
    R.face_edge.resize(F);
    R.planes.resize(4 * size_t(F));
    R.face_sizes.reserve(F);
    R.face_indices.reserve(E);
    std::vector<int32_t> vs;
    vs.reserve(E / 2);
    for (int32_t f = 0; f < S.ffree.bump; ++f) {
      if (!S.f_alive[f]) continue;
      const int32_t nf = fmap[f];
      R.face_edge[nf] = emap[S.f_edge[f]];
      int32_t e = S.f_edge[f], k = 0;
      do {
        const int32_t m = emap[e];
        const int32_t t = S.tail(e);
        R.edge_tail[m] = t;
        R.edge_twin[m] = emap[S.e_twin[e]];
        R.edge_next[m] = emap[S.e_next[e]];
        R.edge_prev[m] = emap[S.e_prev[e]];
        R.edge_face[m] = nf;
        R.face_indices.push_back(t);
        if (S.v_mark[t] != -2) { S.v_mark[t] = -2; vs.push_back(t); }
        ++k;
        e = S.e_next[e];
      } while (e != S.f_edge[f]);
      R.face_sizes.push_back(k);
      double pl[4];
      output_plane(S, f, pl);
      pl[3] *= up;
      for (int q = 0; q < 4; ++q) R.planes[4 * size_t(nf) + q] = pl[q];
    }
    std::sort(vs.begin(), vs.end());
    R.vertex_ids = std::move(vs);
  }
};

}  // namespace qh
