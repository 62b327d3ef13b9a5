// The highest plane of a large hull above a point, without testing every plane: a walk on the
// polar dual, for the final containment check (quickhull.h containment_pass) once points x faces
// is past its all-pairs bound.
//
// With c strictly inside every face plane n_k . x = d_k (h_k = d_k - n_k . c > 0), the hull is
// {x : n_k . (x - c) <= h_k for all k}. Its polar dual is conv{u_k = n_k / h_k}: one dual vertex
// per face, one dual edge per pair of adjacent faces. For a point q, max_k u_k . (q - c) is a
// linear objective over that dual polytope, so a steepest-ascent walk along its edges (the
// simplex method: on a convex polytope a local maximum is the global one) finds the face of
// largest ratio. That maximum is <= 1 exactly when q is inside every plane (G. M. Ziegler,
// "Lectures on Polytopes", Springer 1995, 2.3 polarity; the walk is Dantzig's simplex rule).
//
// The height q is above the worst plane, max_k (n_k . (q - c) - h_k) = max_k h_k (ratio_k - 1),
// follows only in bounds from the largest ratio: <= h_max (ratio - 1) when the ratio is > 1, and
// <= h_min (ratio - 1) when it is <= 1. Where the bound does not decide a cut-off the faces q sees
// are visited (a search over the faces with positive height: on a convex polytope the faces a
// point outside sees form one connected patch) and the height is exact.
//
// A ball about c of radius h_min is inside every plane: a point within it is decided by one
// distance. A walk starts on a face near the point: the face that keeps it as a coplanar record
// (the caller's hint), else a face whose centroid shares its grid cell (FaceGraph), else the
// face a cube map of directions from c gives (6 x side_^2 cells, each with the face of largest
// ratio along its centre direction).
//
// A hull within the fat-plane tolerance of convex, not exactly convex, may have a local maximum
// of the ratio that is not the global one; such a walk stops early and can miss a plane a point
// is above. The check is then weaker there, never wrong about a point it does report.
#pragma once
#include <cmath>
#include <cstdint>
#include <vector>

namespace qh {

// Face adjacency of the live faces, compacted: faces k = 0..nf-1, neighbours adj[off[k]..off[k+1]).
struct FaceGraph {
  std::vector<int32_t> off, adj;
  // A uniform grid over the hull's bounding box, about one cell per face: per cell the last face
  // whose centroid is in it, or -1. A walk from the face near the point stays where the point
  // is; from the cube map's face, on a thin slab, it can end on a face of the far side of a cap
  // whose planes tilt by their tolerance over that distance (a 97k-point prism: a local maximum
  // 85 eps above a point that was 2.35 eps above a side face 7 steps away).
  std::vector<int32_t> grid;
  double glo[3] = {0, 0, 0}, ginv[3] = {0, 0, 0};
  int gn = 0;

  void clear(int32_t nf) {
    off.assign(size_t(nf) + 1, 0);
    adj.clear();
    grid.clear();
    gn = 0;
  }

  // centroid(k, xyz) writes face k's centroid; lo/hi: the box of the hull's vertices
  template <class Centroid>
  void build_grid(int32_t nf, const double lo[3], const double hi[3], Centroid centroid) {
    gn = int(std::ceil(std::cbrt(double(nf))));
    gn = gn < 1 ? 1 : (gn > 256 ? 256 : gn);
    for (int i = 0; i < 3; ++i) {
      glo[i] = lo[i];
      ginv[i] = hi[i] > lo[i] ? gn / (hi[i] - lo[i]) : 0;
    }
    grid.assign(size_t(gn) * size_t(gn) * size_t(gn), -1);
    for (int32_t k = 0; k < nf; ++k) {
      double x[3];
      centroid(k, x);
      grid[cell(x)] = k;
    }
  }

  size_t cell(const double x[3]) const {
    size_t c = 0;
    for (int i = 0; i < 3; ++i) {
      int j = int((x[i] - glo[i]) * ginv[i]);
      j = j < 0 ? 0 : (j >= gn ? gn - 1 : j);
      c = c * size_t(gn) + size_t(j);
    }
    return c;
  }

  // a face whose centroid is in q's cell, or -1
  int32_t near_face(const double q[3]) const { return gn > 0 ? grid[cell(q)] : -1; }
};

class DualWalk {
 public:
  static constexpr int32_t kPatchCap = 4096;  // faces visited per exact height (a point far out)

  // planes: four coefficient arrays over the same nf faces as g; c: a point inside the hull.
  // False when c is not strictly inside every plane (a hull too thin for the dual: the caller
  // falls back to its own check).
  // scale: the hull's half-extents about c per axis; the cube map is laid over directions
  // divided by them, so that a flat or long hull's directions spread over its cells (a torus
  // 1000x wider than thick had every point in the cells about its equator, whose centres look
  // at its caps).
  // cells: another walk over the same faces and c whose cube map this one may share, or null.
  bool init(const double* const* planes, int32_t nf, const FaceGraph& g, const double c[3], const double scale[3],
            const DualWalk* cells = nullptr) {
    g_ = &g;
    nf_ = nf;
    for (int k = 0; k < 3; ++k) {
      c_[k] = c[k];
      s_[k] = scale[k] > 0 ? scale[k] : 1;
    }
    if (nf <= 0) return false;
    u_.resize(size_t(nf));
    nx_ = planes[0]; ny_ = planes[1]; nz_ = planes[2];
    hmin_ = INFINITY;
    hmax_ = 0;
    for (int32_t k = 0; k < nf; ++k) {
      const double h = planes[3][k] - (nx_[k] * c[0] + ny_[k] * c[1] + nz_[k] * c[2]);
      if (!(h > 0) || !std::isfinite(h)) return false;
      hmin_ = std::min(hmin_, h);
      hmax_ = std::max(hmax_, h);
      u_[size_t(k)] = {nx_[k] / h, ny_[k] / h, nz_[k] / h, h};
    }
    seen_.assign(size_t(nf), 0);
    stamp_ = 0;
    // Cube map, two levels: a coarse one walked now, each cell from the previous one's end to
    // its centre direction, and a fine one (a few faces per cell) whose cells are walked from
    // their coarse cell when a point first needs them: a 1e5 sphere (2e5 faces) has a few
    // hundred points to walk, a 1e6 ball (9e3 faces) 2e4, and the fine map's 2.5e4 walks
    // made up all of the sphere's pass.
    side_ = int(std::sqrt(double(nf) / 8));
    side_ = side_ < kCoarse ? kCoarse : (side_ > 64 ? 64 : side_);
    cells_.assign(size_t(6 * side_ * side_), -1);
    if (cells) {  // the other plane set's coarse map: starts only, and its planes are close to these
      coarse_ = cells->coarse_;
      return true;
    }
    coarse_.resize(size_t(6 * kCoarse * kCoarse));
    int32_t k = 0;
    double v;
    for (int a = 0; a < 6; ++a)
      for (int i = 0; i < kCoarse; ++i)
        for (int j = 0; j < kCoarse; ++j) {
          double w[3];
          cube_direction(a, -1 + (2 * i + 1.0) / kCoarse, -1 + (2 * j + 1.0) / kCoarse, w);
          k = ascend(k, w, v);
          coarse_[size_t((a * kCoarse + i) * kCoarse + j)] = k;
        }
    return true;
  }

  // The faces q may be more than `threshold` above (threshold < 0: the faces it is near), for an
  // exact test of each: none when the walk's bound rules them out, else the patch of such faces
  // about the walk's end (compact indices, in out), the walk's end first. False when the patch
  // had more than `cap` faces (out holds the first cap).
  bool faces_above(const double q[3], double threshold, size_t cap, std::vector<int32_t>& out) {
    out.clear();
    const double d[3] = {q[0] - c_[0], q[1] - c_[1], q[2] - c_[2]};
    if (ball(d) <= threshold) return true;
    double v;
    const int32_t k = locate(q, d, -1, v);
    if (bound(v) <= threshold) return true;
    out.push_back(k);  // the largest ratio: the face q is most likely above
    bool whole = true;
    search(k, d, threshold, [&](int32_t m, double) {
      if (m == k) return true;
      if (out.size() >= cap) { whole = false; return false; }
      out.push_back(m);
      return true;
    });
    return whole;
  }

  // Whether q is inside the ball about c that is at least -cutoff below every plane.
  bool in_ball(const double q[3], double cutoff) const {
    const double d[3] = {q[0] - c_[0], q[1] - c_[1], q[2] - c_[2]};
    return ball(d) <= cutoff;
  }

  // An upper bound on the height of q above the hull's planes when that is <= cutoff; otherwise
  // the exact height, with `face` set to the face (compact index) it is above most (-INFINITY as
  // the cut-off asks for the exact height of any point that is outside some plane).
  // hint: a face to start the walk from (compact index), or -1 (locate's own starts).
  double height(const double q[3], double cutoff, int32_t& face, int32_t hint = -1) {
    const double d[3] = {q[0] - c_[0], q[1] - c_[1], q[2] - c_[2]};
    face = -1;
    const double b = ball(d);
    if (b <= cutoff) return b;
    double v;
    const int32_t k = locate(q, d, hint, v);
    const double ub = bound(v);
    if (ub <= cutoff || !(v > 1)) { face = k; return ub; }
    return patch(k, d, face);
  }

 private:
  const FaceGraph* g_ = nullptr;
  int32_t nf_ = 0;
  double c_[3] = {0, 0, 0}, s_[3] = {1, 1, 1};
  const double *nx_ = nullptr, *ny_ = nullptr, *nz_ = nullptr;
  // a dual vertex and h_k in one half cache line: the walks' loads are random over the faces
  struct Dual {
    double x, y, z, h;
  };
  std::vector<Dual> u_;
  double hmin_ = 0, hmax_ = 0;
  int side_ = 4;  // cube-map cells along each edge of a cube face
  static constexpr int kCoarse = 8;
  std::vector<int32_t> coarse_, cells_, seen_, stack_;
  int32_t stamp_ = 0;

  void cube_direction(int a, double x, double y, double w[3]) const {
    const int ax = a >> 1;
    w[ax] = (a & 1) ? -1.0 : 1.0;
    w[(ax + 1) % 3] = x;
    w[(ax + 2) % 3] = y;
    for (int k = 0; k < 3; ++k) w[k] *= s_[k];
  }

  // The start of a walk for q - c: its fine cell's face, walked to first from the coarse cell's.
  int32_t start(double dx, double dy, double dz) {
    const double d[3] = {dx / s_[0], dy / s_[1], dz / s_[2]};
    const double ad[3] = {std::fabs(d[0]), std::fabs(d[1]), std::fabs(d[2])};
    const int ax = (ad[0] >= ad[1] && ad[0] >= ad[2]) ? 0 : (ad[1] >= ad[2] ? 1 : 2);
    if (!(ad[ax] > 0)) return 0;
    const int a = 2 * ax + (d[ax] < 0 ? 1 : 0);
    const double tx = d[(ax + 1) % 3] / ad[ax], ty = d[(ax + 2) % 3] / ad[ax];
    auto cell = [](double t, int side) {
      const int c = int((t + 1) * 0.5 * side);
      return c < 0 ? 0 : (c >= side ? side - 1 : c);
    };
    const int i = cell(tx, side_), j = cell(ty, side_);
    int32_t& k = cells_[size_t((a * side_ + i) * side_ + j)];
    if (k < 0) {
      double w[3], v;
      cube_direction(a, -1 + (2 * i + 1.0) / side_, -1 + (2 * j + 1.0) / side_, w);
      k = ascend(coarse_[size_t((a * kCoarse + cell(tx, kCoarse)) * kCoarse + cell(ty, kCoarse))], w, v);
    }
    return k;
  }

  // An upper bound on the height of q = c + d above every plane: n_k . d - h_k <= |d| - h_min
  // for unit n_k (the ball about c).
  double ball(const double d[3]) const { return std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]) - hmin_; }

  // The face of largest ratio for q = c + d (v: that ratio), walked from the hint, else from a
  // face whose centroid shares q's grid cell, else from the cube map's face.
  int32_t locate(const double q[3], const double d[3], int32_t hint, double& v) {
    if (hint < 0) hint = g_->near_face(q);
    return ascend(hint >= 0 ? hint : start(d[0], d[1], d[2]), d, v);
  }

  // the height bound of a point whose largest ratio is v (see the top)
  double bound(double v) const { return v > 1 ? hmax_ * (v - 1) : hmin_ * (v - 1); }
  double ratio(int32_t k, const double w[3]) const {
    const Dual& u = u_[size_t(k)];
    return u.x * w[0] + u.y * w[1] + u.z * w[2];
  }

  // Steepest ascent of u_k . w from face k; strictly increasing, so it ends (bounded anyway).
  int32_t ascend(int32_t k, const double w[3], double& v) const {
    const double wx = w[0], wy = w[1], wz = w[2];
    v = ratio(k, w);
    for (int32_t steps = 0; steps < nf_; ++steps) {
      int32_t best = -1;
      double bv = v;
      for (int32_t a = g_->off[size_t(k)]; a < g_->off[size_t(k) + 1]; ++a) {
        const int32_t m = g_->adj[size_t(a)];
        const Dual& u = u_[size_t(m)];
        const double x = u.x * wx + u.y * wy + u.z * wz;
        if (x > bv) { bv = x; best = m; }
      }
      if (best < 0) break;
      k = best;
      v = bv;
    }
    return k;
  }

  // The exact height over the patch of faces with positive height about face k (which has one).
  double patch(int32_t k, const double d[3], int32_t& face) {
    double best = -INFINITY;
    face = k;
    search(k, d, 0.0, [&](int32_t m, double x) {
      if (x > best) { best = x; face = m; }
      return true;
    });
    return best;
  }

  // Visits face k and every face reached from it through faces more than `threshold` above q
  // (d = q - c), calling visit(m, height) for each of those (kPatchCap faces at most) until
  // visit returns false.
  template <class Visit>
  void search(int32_t k, const double d[3], double threshold, Visit visit) {
    if (++stamp_ == 0) { std::fill(seen_.begin(), seen_.end(), 0); stamp_ = 1; }
    auto hgt = [&](int32_t m) { return nx_[m] * d[0] + ny_[m] * d[1] + nz_[m] * d[2] - u_[size_t(m)].h; };
    stack_.clear();
    stack_.push_back(k);
    seen_[size_t(k)] = stamp_;
    const double h0 = hgt(k);
    if (h0 > threshold && !visit(k, h0)) return;
    for (int32_t visited = 0; !stack_.empty() && visited < kPatchCap; ++visited) {
      const int32_t f = stack_.back();
      stack_.pop_back();
      for (int32_t a = g_->off[size_t(f)]; a < g_->off[size_t(f) + 1]; ++a) {
        const int32_t m = g_->adj[size_t(a)];
        if (seen_[size_t(m)] == stamp_) continue;
        seen_[size_t(m)] = stamp_;
        const double x = hgt(m);
        if (!(x > threshold)) continue;
        if (!visit(m, x)) return;
        stack_.push_back(m);
      }
    }
  }
};

}  // namespace qh
