// Plane thickness ("fat plane" epsilon) strategies. Names and formulas are fixed by DESIGN.md §4.
// eps_m is FLT_EPSILON or DBL_EPSILON by working precision, M = max|coord|,
// S = max|x| + max|y| + max|z|, all measured on the (rescaled) working coordinates.
#pragma once
#include <algorithm>
#include <cfloat>
#include <cmath>

namespace qh {

enum class Strategy : int {
  Talk = 0,      // 3 * S * eps_m                         (the talk, "Quickhull 3D: Epsilon"; Jolt, Lloyd, three.js)
  Qhull = 1,     // 2 * eps_m * (3 * min(sqrt3 * M, S) * 1.01 + M)   (Qhull geom2_r.c qh_distround, x2 as its premerge centrum)
  Extent = 2,    // 3 * eps_m * |AABB diagonal|           (translation invariant; too small far from the origin)
  Scaled = 3,    // 1e-4 * M (float32), 1e-7 * M (float64) (akuukka quickhull / manifold3d)
  Absolute = 4,  // tolerance (input units)               (a fixed merge radius)
  Margin = 5,    // max(talk, tolerance)                  (the talk: absolute merge radius from the collision margin)
  Exact = 6,     // 0, visibility and coplanarity decided by exact orient3d
};

struct Extents {
  double M = 0, S = 0, diag = 0;
};

// Returns the plane thickness in working units. `tolerance` is already in working units.
inline double strategy_epsilon(Strategy s, const Extents& e, bool is_float, double tolerance) {
  const double em = is_float ? double(FLT_EPSILON) : DBL_EPSILON;
  const double talk = 3.0 * e.S * em;
  switch (s) {
    case Strategy::Talk: return talk;
    case Strategy::Qhull: return 2.0 * em * (3.0 * std::min(std::sqrt(3.0) * e.M, e.S) * 1.01 + e.M);
    case Strategy::Extent: return 3.0 * em * e.diag;
    case Strategy::Scaled: return (is_float ? 1e-4 : 1e-7) * e.M;
    case Strategy::Absolute: return tolerance;
    case Strategy::Margin: return std::max(talk, tolerance);
    case Strategy::Exact: return 0.0;
  }
  return talk;
}

}  // namespace qh
