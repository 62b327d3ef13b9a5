// Planted bugs for the lab's detection-power runs (issue 8). Off by default: S.mutant == 0 and
// each site is one integer compare on a path that is not the inner plane-test loop, so the
// unmutated build pays nothing measurable. Each names the line of the talk it violates; the
// Python side (hull_impl/strategies.py MUTANTS) carries the same list with these docs.
#pragma once

namespace qh {

enum Mutant : int {
  kNone = 0,
  kSkipMerge = 1,          // "So in 3D we now merge faces across non-convex edges" -- never merge
  kOneWayConvexity = 2,    // "If both tests are true the edge is convex" -- test one face only
  kTinyEpsilon = 3,        // "we need an epsilon to define the fat planes" -- epsilon 1000x too small
  kNoCentroidShift = 4,    // "We can improve precision by moving any vertex of the polygon into the origin"
  kVertexNotCentroid = 5,  // "The face center is simply the average of the face vertices" -- uses one vertex
  kSkipRepair = 6,         // "When we merge faces we check for this error and fix it immediately!"
  kDropOrphans = 7,        // "We handle this by simply partitioning these orphaned vertices to the new faces"
  kFirstVisibleFace = 8,   // "assign each point to its closest face" -- first face it is outside of
  kAbsoluteEpsilon = 9,    // "We like to define a relative tolerance which takes the size of the input into account"
  kVisibleOnPlane = 10,    // "A point is in front of the plane if its distance is larger than epsilon" -- >= 0
  kHorizonOverflow = 11,   // "Also account for temporary allocations (e.g. horizon faces)" -- writes past the pool
  kMergeForever = 12,      // "until we repaired all possible defects" -- re-checks a merged face forever
  kSkipValidate = 13,      // a failed self-check must give "failed", never a broken hull marked ok
};

}  // namespace qh
