// Exact orientation predicate for the `exact` strategy.
//
// orient3d(a, b, c, d) = (d - a) . ((b - a) x (c - a)): positive when d lies above the plane of the
// counter-clockwise triangle (a, b, c) (the side its right-handed normal points to), negative
// below, zero exactly when the four points are coplanar. (Shewchuk's orient3d has the opposite
// sign convention.)
//
// Two stages in the spirit of J. R. Shewchuk, "Adaptive Precision Floating-Point Arithmetic and
// Fast Robust Geometric Predicates", Discrete & Computational Geometry 18 (1997):
//  1. a double-precision evaluation with his static error bound o3derrboundA = (7 + 56u)u times
//     the permanent; if |det| exceeds it the sign is certain;
//  2. otherwise an exact evaluation with floating-point expansions (Two-Sum, Two-Product by FMA,
//     Grow-Expansion, Scale-Expansion with zero elimination), whose sign is that of the largest
//     component. Inputs are doubles (floats convert exactly). Products of subnormal differences can
//     underflow; the caller rescales inputs to max|coord| in [0.5, 1) so this needs differences
//     below 2^-500, which no fat-plane decision depends on.
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdint>

namespace qh {
namespace exact {

inline void two_sum(double a, double b, double& x, double& y) {
  x = a + b;
  double bv = x - a, av = x - bv;
  y = (a - av) + (b - bv);
}
inline void fast_two_sum(double a, double b, double& x, double& y) {  // needs |a| >= |b|
  x = a + b;
  y = b - (x - a);
}
inline void two_diff(double a, double b, double& x, double& y) {
  x = a - b;
  double bv = a - x, av = x + bv;
  y = (a - av) + (bv - b);
}
inline void two_product(double a, double b, double& x, double& y) {
  x = a * b;
  y = std::fma(a, b, -x);
}

// h = e + b; e non-overlapping, increasing magnitude; returns length of h (zero-eliminated).
inline int grow_expansion(int elen, const double* e, double b, double* h) {
  double q = b;
  int n = 0;
  for (int i = 0; i < elen; ++i) {
    double s, t;
    two_sum(q, e[i], s, t);
    q = s;
    if (t != 0.0) h[n++] = t;
  }
  if (q != 0.0 || n == 0) h[n++] = q;
  return n;
}

// h = e + f by repeated Grow-Expansion (Shewchuk's Expansion-Sum). h may not alias e or f.
inline int expansion_sum(int elen, const double* e, int flen, const double* f, double* h) {
  double tmp[512];
  int n = elen;
  for (int i = 0; i < elen; ++i) h[i] = e[i];
  for (int j = 0; j < flen; ++j) {
    n = grow_expansion(n, h, f[j], tmp);
    for (int i = 0; i < n; ++i) h[i] = tmp[i];
  }
  return n;
}

// h = b * e (Scale-Expansion with zero elimination).
inline int scale_expansion(int elen, const double* e, double b, double* h) {
  double q, t;
  int n = 0;
  two_product(e[0], b, q, t);
  if (t != 0.0) h[n++] = t;
  for (int i = 1; i < elen; ++i) {
    double p1, p0, s;
    two_product(e[i], b, p1, p0);
    two_sum(q, p0, s, t);
    if (t != 0.0) h[n++] = t;
    fast_two_sum(p1, s, q, t);
    if (t != 0.0) h[n++] = t;
  }
  if (q != 0.0 || n == 0) h[n++] = q;
  return n;
}

// h = e * f.
inline int expansion_product(int elen, const double* e, int flen, const double* f, double* h) {
  double part[512], acc[512];
  int n = 0;
  acc[0] = 0.0;
  n = 1;
  for (int j = 0; j < flen; ++j) {
    int m = scale_expansion(elen, e, f[j], part);
    n = expansion_sum(n, acc, m, part, h);
    for (int i = 0; i < n; ++i) acc[i] = h[i];
  }
  for (int i = 0; i < n; ++i) h[i] = acc[i];
  return n;
}

inline int negate(int n, double* e) {
  for (int i = 0; i < n; ++i) e[i] = -e[i];
  return n;
}

inline double sign_of(int n, const double* e) { return e[n - 1]; }

// (d - a) . ((b - a) x (c - a)) as an exact expansion in `total` (room for 512 components),
// returning its length; each argument a pointer to 3 doubles.
inline int orient3d_expansion(const double* a, const double* b, const double* c, const double* d, double* total) {
  double u[3][2], v[3][2], w[3][2];  // exact differences as 2-component expansions
  for (int k = 0; k < 3; ++k) {
    two_diff(b[k], a[k], u[k][1], u[k][0]);
    two_diff(c[k], a[k], v[k][1], v[k][0]);
    two_diff(d[k], a[k], w[k][1], w[k][0]);
  }
  auto len2 = [](double (&x)[2], double* out) {
    int n = 0;
    if (x[0] != 0.0) out[n++] = x[0];
    if (x[1] != 0.0 || n == 0) out[n++] = x[1];
    return n;
  };
  double U[3][2], V[3][2], W[3][2];
  int nu[3], nv[3], nw[3];
  for (int k = 0; k < 3; ++k) {
    nu[k] = len2(u[k], U[k]);
    nv[k] = len2(v[k], V[k]);
    nw[k] = len2(w[k], W[k]);
  }
  // cross component i = u_j v_k - u_k v_j with (i, j, k) cyclic
  int nt = 1;
  total[0] = 0.0;
  for (int i = 0; i < 3; ++i) {
    int j = (i + 1) % 3, k = (i + 2) % 3;
    double p1[16], p2[16], cr[32], term[128], tmp[512];
    int n1 = expansion_product(nu[j], U[j], nv[k], V[k], p1);
    int n2 = expansion_product(nu[k], U[k], nv[j], V[j], p2);
    negate(n2, p2);
    int nc = expansion_sum(n1, p1, n2, p2, cr);
    int nterm = expansion_product(nc, cr, nw[i], W[i], term);
    nt = expansion_sum(nt, total, nterm, term, tmp);
    for (int q = 0; q < nt; ++q) total[q] = tmp[q];
  }
  return nt;
}

// Exact sign of (d - a) . ((b - a) x (c - a)).
inline int orient3d_exact(const double* a, const double* b, const double* c, const double* d) {
  double total[512];
  const int nt = orient3d_expansion(a, b, c, d, total);
  double s = sign_of(nt, total);
  return (s > 0) - (s < 0);
}

// The sum of an expansion, its components added from the smallest: within a few ulps of the
// exact value (the components do not overlap, so each addition rounds once at most).
inline double estimate(int n, const double* e) {
  double s = 0;
  for (int q = 0; q < n; ++q) s += e[q];
  return s;
}

// n . q - w for doubles n, q, w, with every product exact (Two-Product) and the four terms summed
// as an expansion: the height of q over the plane (n, w) taken as exact, within a few ulps of
// the height rather than a few ulps of |q| (used where a height is compared with a bound a few
// ulps of the coordinates wide: float64 builds' 2 eps).
inline double plane_height(const double n[3], double w, const double q[3]) {
  double h[8], acc[8], tmp[8];
  int m = 1;
  acc[0] = -w;
  for (int k = 0; k < 3; ++k) {
    two_product(n[k], q[k], h[1], h[0]);
    const int nh = (h[0] != 0.0) ? 2 : 1;
    const double* hp = (h[0] != 0.0) ? h : h + 1;
    m = expansion_sum(m, acc, nh, hp, tmp);
    for (int i = 0; i < m; ++i) acc[i] = tmp[i];
  }
  return estimate(m, acc);
}

// Normal (b - a) x (c - a) evaluated exactly and rounded once per component: accurate even for
// slivers whose double cross product is all cancellation (used for exact-strategy face planes).
inline void cross_rounded(const double* a, const double* b, const double* c, double out[3]) {
  double u[3][2], v[3][2];
  for (int k = 0; k < 3; ++k) {
    two_diff(b[k], a[k], u[k][1], u[k][0]);
    two_diff(c[k], a[k], v[k][1], v[k][0]);
  }
  for (int i = 0; i < 3; ++i) {
    const int j = (i + 1) % 3, k = (i + 2) % 3;
    double p1[16], p2[16], cr[32];
    int n1 = expansion_product(2, u[j], 2, v[k], p1);
    int n2 = expansion_product(2, u[k], 2, v[j], p2);
    negate(n2, p2);
    int nc = expansion_sum(n1, p1, n2, p2, cr);
    double s = 0;
    for (int q = 0; q < nc; ++q) s += cr[q];  // increasing magnitude: the sum rounds well
    out[i] = s;
  }
}

// ---- underflow-proof fallback (beyond Shewchuk's paper, whose expansions assume no underflow)
// Every double is an integer multiple of 2^-1074, so with coordinates read as such integers the
// determinant is an integer polynomial evaluated exactly in fixed-width big integers (32-bit
// limbs; |x| < 2^1024 gives at most 2098 bits per coordinate, 3 x 2100 + 2 bits per product
// sum). Slow, so only used when some input is tiny enough for an expansion product to underflow:
// fuzz inputs with subnormal jitter on an octahedron (clustered, 6 points) got a wrong sign from
// the expansions and a tetrahedron with a "concave" edge.
struct BigInt {
  static constexpr int kLimbs = 204;
  uint32_t m[kLimbs];
  int n = 0;     // limbs in use (m[n-1] != 0), 0 for zero
  int sign = 0;  // -1, 0, +1
};
inline void big_from_double(double x, BigInt& r) {
  r.n = 0;
  r.sign = (x > 0) - (x < 0);
  for (int k = 0; k < BigInt::kLimbs; ++k) r.m[k] = 0;
  if (x == 0) return;
  int e;
  const double fr = std::frexp(std::fabs(x), &e);  // |x| = fr 2^e, fr in [0.5, 1)
  const uint64_t mant = uint64_t(std::ldexp(fr, 53));  // |x| = mant 2^(e-53), exact
  const int shift = e - 53 + 1074;                     // >= 0 for every double
  const int limb = shift / 32, bit = shift % 32;
  const unsigned __int128 v = (unsigned __int128)mant << bit;
  for (int k = 0; k < 4; ++k) r.m[limb + k] = uint32_t(v >> (32 * k));
  r.n = limb + 4;
  while (r.n > 0 && r.m[r.n - 1] == 0) --r.n;
}
inline int big_cmp_mag(const BigInt& a, const BigInt& b) {
  if (a.n != b.n) return a.n < b.n ? -1 : 1;
  for (int k = a.n - 1; k >= 0; --k)
    if (a.m[k] != b.m[k]) return a.m[k] < b.m[k] ? -1 : 1;
  return 0;
}
// r = a + sb * b (sb = +1 or -1); r may not alias a or b.
inline void big_add(const BigInt& a, const BigInt& b, int sb, BigInt& r) {
  const int bs = b.sign * sb;
  for (int k = 0; k < BigInt::kLimbs; ++k) r.m[k] = 0;
  if (bs == 0) { r = a; return; }
  if (a.sign == 0) { r = b; r.sign = bs; return; }
  const int n = std::max(a.n, b.n);
  if (a.sign == bs) {
    uint64_t carry = 0;
    for (int k = 0; k < n; ++k) {
      const uint64_t t = uint64_t(k < a.n ? a.m[k] : 0) + (k < b.n ? b.m[k] : 0) + carry;
      r.m[k] = uint32_t(t);
      carry = t >> 32;
    }
    r.n = n;
    if (carry && n < BigInt::kLimbs) r.m[r.n++] = uint32_t(carry);
    r.sign = a.sign;
    return;
  }
  const int c = big_cmp_mag(a, b);
  if (c == 0) { r.n = 0; r.sign = 0; return; }
  const BigInt& hi = c > 0 ? a : b;
  const BigInt& lo = c > 0 ? b : a;
  int64_t borrow = 0;
  for (int k = 0; k < hi.n; ++k) {
    int64_t t = int64_t(hi.m[k]) - (k < lo.n ? lo.m[k] : 0) - borrow;
    borrow = t < 0;
    if (t < 0) t += int64_t(1) << 32;
    r.m[k] = uint32_t(t);
  }
  r.n = hi.n;
  while (r.n > 0 && r.m[r.n - 1] == 0) --r.n;
  r.sign = c > 0 ? a.sign : bs;
}
inline void big_mul(const BigInt& a, const BigInt& b, BigInt& r) {
  for (int k = 0; k < BigInt::kLimbs; ++k) r.m[k] = 0;
  r.sign = a.sign * b.sign;
  r.n = 0;
  if (r.sign == 0) return;
  for (int i = 0; i < a.n; ++i) {
    uint64_t carry = 0;
    for (int j = 0; j < b.n && i + j < BigInt::kLimbs; ++j) {
      const uint64_t t = uint64_t(a.m[i]) * b.m[j] + r.m[i + j] + carry;
      r.m[i + j] = uint32_t(t);
      carry = t >> 32;
    }
    if (i + b.n < BigInt::kLimbs) r.m[i + b.n] = uint32_t(carry);
  }
  r.n = std::min(a.n + b.n, BigInt::kLimbs);
  while (r.n > 0 && r.m[r.n - 1] == 0) --r.n;
}
// Kept out of line: its 13 kB of big integers must not enlarge the frame of the filtered
// orient3d, which runs on every exact plane test.
#if defined(__GNUC__)
__attribute__((noinline))
#endif
inline int orient3d_bigint(const double* a, const double* b, const double* c, const double* d) {
  BigInt A[3], u[3], v[3], w[3], t0, t1, t2;
  for (int k = 0; k < 3; ++k) {
    big_from_double(a[k], A[k]);
    big_from_double(b[k], t0); big_add(t0, A[k], -1, u[k]);
    big_from_double(c[k], t0); big_add(t0, A[k], -1, v[k]);
    big_from_double(d[k], t0); big_add(t0, A[k], -1, w[k]);
  }
  BigInt det, acc;
  det.n = 0; det.sign = 0;
  for (int k = 0; k < BigInt::kLimbs; ++k) det.m[k] = 0;
  for (int i = 0; i < 3; ++i) {
    const int j = (i + 1) % 3, k = (i + 2) % 3;
    big_mul(u[j], v[k], t0);
    big_mul(u[k], v[j], t1);
    big_add(t0, t1, -1, t2);  // cross component i
    big_mul(t2, w[i], t0);
    big_add(det, t0, 1, acc);
    det = acc;
  }
  return det.sign;
}
// Could an expansion product in orient3d_exact underflow? Not when every nonzero coordinate is
// at least 2^-200 in magnitude: every difference and its rounding error is then a multiple of
// 2^-253, so every product of three is a multiple of 2^-759, far above the subnormal range.
inline bool may_underflow(const double* a, const double* b, const double* c, const double* d) {
  const double tiny = 6.223015277861142e-61;  // 2^-200
  for (const double* p : {a, b, c, d})
    for (int k = 0; k < 3; ++k)
      if (p[k] != 0.0 && std::fabs(p[k]) < tiny) return true;
  return false;
}

// The exact stages, out of line so the filtered orient3d stays small enough to inline.
#if defined(__GNUC__)
__attribute__((noinline))
#endif
inline int orient3d_slow(const double* a, const double* b, const double* c, const double* d) {
  if (may_underflow(a, b, c, d)) return orient3d_bigint(a, b, c, d);
  return orient3d_exact(a, b, c, d);
}

// Filtered orient3d: the double evaluation decides whenever its error bound allows.
inline int orient3d(const double* a, const double* b, const double* c, const double* d) {
  const double ux = b[0] - a[0], uy = b[1] - a[1], uz = b[2] - a[2];
  const double vx = c[0] - a[0], vy = c[1] - a[1], vz = c[2] - a[2];
  const double wx = d[0] - a[0], wy = d[1] - a[1], wz = d[2] - a[2];
  const double cx = uy * vz - uz * vy, cy = uz * vx - ux * vz, cz = ux * vy - uy * vx;
  const double det = wx * cx + wy * cy + wz * cz;
  const double perm = std::fabs(wx) * (std::fabs(uy * vz) + std::fabs(uz * vy)) +
                      std::fabs(wy) * (std::fabs(uz * vx) + std::fabs(ux * vz)) +
                      std::fabs(wz) * (std::fabs(ux * vy) + std::fabs(uy * vx));
  const double u = 1.1102230246251565e-16;  // 2^-53
  // Shewchuk's relative bound, plus an absolute 2^-1000 for the products that may have rounded
  // in the subnormal range (each off by at most 2^-1075, a few of them, times factors < 2^11):
  // the relative bound assumes no underflow
  const double bound = (7.0 + 56.0 * u) * u * perm + 9.332636185032189e-302;
  if (det > bound) return 1;
  if (-det > bound) return -1;
  return orient3d_slow(a, b, c, d);
}

}  // namespace exact
}  // namespace qh
