"""The verdict type shared by every oracle.

Severity:
- ``"error"``: an invariant of a convex hull is violated at the stated tolerance (the hull is wrong:
  broken topology, a concave or unmerged coplanar edge, a reflex polygon corner, a point outside, a
  vertex missing or inside, a wrong degenerate/ok status). Campaigns count these as failures.
- ``"warning"``: a quality issue that a correct hull may legitimately have (a polygon bent by more
  than ε but within k·ε, a polygon corner reflex by more than ε but within k·ε, a face thinner
  than ε). Reported, never a failure by itself.

``measure`` is the worst violation of the finding: in units of ε for geometric oracles (how far past
the tolerance threshold the worst element lies, divided by ε), and a plain count for topological
ones (integrity, polygon, euler, vertex_degree). ``elements`` lists the offending face, vertex or
point indices (face indices index the ``faces`` argument; vertex/point indices index ``points``).
"""
from __future__ import annotations

from dataclasses import dataclass, field

ORACLES = (
    "integrity", "polygon", "euler", "vertex_degree", "convexity", "planarity", "orientation",
    "containment", "lost_vertex", "interior_vertex", "degenerate_status", "epsilon",
)
SEVERITIES = ("error", "warning")


@dataclass
class Finding:
    """One oracle's verdict on one kind of violation (all offending elements together)."""

    oracle: str
    severity: str
    message: str
    measure: float
    elements: list[int] = field(default_factory=list)

    def __post_init__(self) -> None:
        if self.oracle not in ORACLES:
            raise ValueError(f"Finding.oracle: unknown oracle {self.oracle!r}")
        if self.severity not in SEVERITIES:
            raise ValueError(f"Finding.severity: expected 'error' or 'warning', got {self.severity!r}")
        self.measure = float(self.measure)
        self.elements = [int(e) for e in self.elements]

    def to_dict(self) -> dict:
        return {"oracle": self.oracle, "severity": self.severity, "message": self.message,
                "measure": self.measure, "elements": list(self.elements)}


def preview(ids, limit: int = 8) -> str:
    """A short text list of indices for messages: '3, 7, 9 (+12 more)'."""
    ids = [int(i) for i in ids]
    head = ", ".join(str(i) for i in ids[:limit])
    return head + (f" (+{len(ids) - limit} more)" if len(ids) > limit else "")
