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

``kind`` names *which* violation of the oracle it is (``KINDS``): one oracle checks several
things (``convexity``: a concave edge, a coplanar unmerged edge, a reflex polygon corner), and two
findings are the same defect only when oracle, severity and kind agree (the shrinker keeps a
candidate only then). Every oracle here sets it; a finding built without one (a plug-in checker,
a file written before the field existed) gets the kind its oracle and message imply
(``derive_kind``), so old corpus files still load and shrink as the same defect.
"""
from __future__ import annotations

import re
from dataclasses import dataclass, field

ORACLES = (
    "integrity", "polygon", "euler", "vertex_degree", "convexity", "planarity", "orientation",
    "containment", "lost_vertex", "interior_vertex", "degenerate_status", "epsilon",
)
SEVERITIES = ("error", "warning")
#: The word every harness message about a hull built but not judged carries (``pool.py``), by
#: which ``derive_kind`` tells ``judge_timeout``/``judge_crash`` from a build's hang or crash.
JUDGING = "judging"

#: The kinds each oracle reports (harness findings: ``crash`` → the signal name or
#: ``exit_code_N``, or ``judge_crash`` when the worker died while the oracles judged a hull it had
#: built; ``hang`` → ``timeout`` (the build overran), or ``judge_timeout`` (the hull was built but
#: judging overran); ``error`` → the exception type when the message names one, else ``error``;
#: ``self_check`` → the class of failure the hull's message names, ``failed_status`` for any
#: other). The two ``judge_*`` kinds are ``warning`` findings: the hull was never judged, so
#: nothing is known against it.
KINDS: dict[str, tuple[str, ...]] = {
    "integrity": ("duplicate_edge", "open_edge", "mesh"),
    "polygon": ("no_faces", "short_face", "index_out_of_range", "repeated_index",
                "zero_length_edge"),
    "euler": ("characteristic", "too_many_edges", "too_many_faces"),
    "vertex_degree": ("low_degree",),
    "convexity": ("concave_edge", "coplanar_edge", "reflex_corner"),
    "planarity": ("bent_polygon",),
    "orientation": ("inward_face", "negative_volume"),
    "containment": ("point_outside",),
    "lost_vertex": ("vertex_outside",),
    "interior_vertex": ("vertex_inside",),
    "degenerate_status": ("ok_on_flat", "degenerate_on_solid"),
    "epsilon": ("margin_below_talk", "exact_nonzero", "formula_mismatch"),
    "hang": ("timeout", "judge_timeout"),
    "self_check": ("failed_bent_face", "failed_containment", "failed_inward_face",
                   "failed_horizon", "failed_repair", "failed_iteration_limit", "failed_status"),
}

#: The harness kinds of a hull that was built but never judged (``warning`` findings).
UNJUDGED_KINDS = ("judge_timeout", "judge_crash")

# Message shapes of the oracles above (their own wording; the first pattern that matches wins).
_MESSAGE_KINDS: dict[str, tuple[tuple[str, str], ...]] = {
    "integrity": (("used by more than one face", "duplicate_edge"),
                  ("without an opposite half-edge", "open_edge"), ("", "mesh")),
    "polygon": (("no faces", "no_faces"), ("fewer than 3 corners", "short_face"),
                ("an index outside", "index_out_of_range"), ("a repeated index", "repeated_index"),
                ("consecutive corners at the same point", "zero_length_edge")),
    "euler": (("V - E + F", "characteristic"), ("E = ", "too_many_edges"),
              ("F = ", "too_many_faces")),
    "convexity": (("concave edge", "concave_edge"), ("coplanar (unmerged) edge", "coplanar_edge"),
                  ("reflex polygon corner", "reflex_corner")),
    "orientation": (("facing inward", "inward_face"), ("signed volume", "negative_volume")),
    "degenerate_status": (("status ok", "ok_on_flat"), ("status degenerate", "degenerate_on_solid")),
    "epsilon": (("margin", "margin_below_talk"), ("must report", "exact_nonzero"),
                ("formula", "formula_mismatch")),
    # our hull's failure messages (hull_impl, Result.message) by class; another hull's "failed"
    # is failed_status
    "self_check": (("off its face plane", "failed_bent_face"), ("containment", "failed_containment"),
                   ("does not face outward", "failed_inward_face"), ("horizon", "failed_horizon"),
                   ("iteration limit", "failed_iteration_limit"), ("repair", "failed_repair"),
                   ("", "failed_status")),
    # the pool's wording (harness/pool.py): only a judging overrun says "judging"
    "hang": ((JUDGING, "judge_timeout"), ("", "timeout")),
}
_EXCEPTION = re.compile(r"\b([A-Z]\w*(?:Error|Exception|Exit|Interrupt))\b")
_SIGNAL = re.compile(r"\b(SIG[A-Z0-9]+)\b|exit code (-?\d+)")


def derive_kind(oracle: str, message: str) -> str:
    """The kind an ``oracle`` finding with this ``message`` is (``KINDS``); ``""`` when the
    message says nothing the oracle's kinds are told apart by."""
    message = message or ""
    if oracle in _MESSAGE_KINDS:
        for needle, kind in _MESSAGE_KINDS[oracle]:
            if needle in message:
                return kind
        return ""
    if oracle in KINDS and len(KINDS[oracle]) == 1:
        return KINDS[oracle][0]
    if oracle == "crash":
        if JUDGING in message:  # it names the signal too: test this first
            return "judge_crash"
        m = _SIGNAL.search(message)
        if m:
            return m.group(1) or f"exit_code_{m.group(2)}"
        return "crash"
    if oracle == "error":
        m = _EXCEPTION.search(message)
        return m.group(1) if m else "error"
    return ""


def finding_kind(f: object) -> str:
    """The kind of a finding given as a ``Finding``, a dict or any object with its fields: its
    ``kind`` when set, else ``derive_kind(oracle, message)``."""
    get = (lambda k: f.get(k)) if isinstance(f, dict) else (lambda k: getattr(f, k, None))
    return str(get("kind") or derive_kind(str(get("oracle") or ""), str(get("message") or "")))


def unjudged_findings(findings) -> list:
    """The findings (as ``finding_kind`` takes them) saying a built hull was not judged: kinds
    ``UNJUDGED_KINDS``."""
    return [f for f in findings if finding_kind(f) in UNJUDGED_KINDS]


@dataclass
class Finding:
    """One oracle's verdict on one kind of violation (all offending elements together)."""

    oracle: str
    severity: str
    message: str
    measure: float
    elements: list[int] = field(default_factory=list)
    kind: str = ""

    def __post_init__(self) -> None:
        if self.oracle not in ORACLES:
            raise ValueError(f"Finding.oracle: unknown oracle {self.oracle!r}")
        if self.severity not in SEVERITIES:
            raise ValueError(f"Finding.severity: expected 'error' or 'warning', got {self.severity!r}")
        self.measure = float(self.measure)
        self.elements = [int(e) for e in self.elements]
        if not self.kind:
            self.kind = derive_kind(self.oracle, self.message)

    def to_dict(self) -> dict:
        return {"oracle": self.oracle, "severity": self.severity, "message": self.message,
                "measure": self.measure, "elements": list(self.elements), "kind": self.kind}


def preview(ids, limit: int = 8) -> str:
    """A short text list of indices for messages: '3, 7, 9 (+12 more)'."""
    ids = [int(i) for i in ids]
    head = ", ".join(str(i) for i in ids[:limit])
    return head + (f" (+{len(ids) - limit} more)" if len(ids) > limit else "")
