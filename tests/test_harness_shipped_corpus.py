"""The shipped corpus (repo ``corpus/``): 18 public failure inputs, kept replayable."""
import json
from pathlib import Path

import numpy as np
import pytest

from qhlab.harness import corpus

ROOT = Path(__file__).resolve().parent.parent
CORPUS = ROOT / "corpus"
PROVENANCE = ("source", "implementation", "summary", "expected_behavior", "tags", "num_points")


def test_public_inputs_are_shipped_with_provenance():
    public = [p for p in corpus.list_entries(CORPUS) if p.parent.name.startswith("public-")]
    assert len(public) == 18
    for js in public:
        points, meta = corpus.load_entry(js)
        assert all(k in meta for k in PROVENANCE), js
        assert len(points) == meta["num_points"] == meta["n_points"]
        assert np.isfinite(points).all()
        assert set(corpus.ENTRY_KEYS) <= set(meta)
        assert meta["replay"] == f".venv/bin/qhlab replay corpus/{js.parent.name}/{js.name}"
        assert js.stem == corpus.points_sha1(points)


def _hull_and_oracles_available() -> bool:
    try:
        from qhlab.hull_impl import quickhull  # noqa: F401
        from qhlab.oracles import check  # noqa: F401
    except ImportError:
        return False
    return True


@pytest.mark.skipif(not _hull_and_oracles_available(), reason="hull_impl or oracles not built yet")
def test_shipped_corpus_replays_clean_against_our_hull():
    from qhlab.harness.replay import replay

    outcomes = replay([CORPUS], jobs=2, timeout=30)
    failing = {o.path.parent.name: [f"{f['oracle']}: {f['message']}" for f in o.findings]
               for o in outcomes if o.still_failing}
    assert not failing, json.dumps(failing, indent=1)
