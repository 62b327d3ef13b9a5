import json
from pathlib import Path

import numpy as np
import pytest

from qhlab.harness import corpus

FIX = Path(__file__).parent / "fixtures" / "public"


def test_entry_roundtrip_has_all_design_keys(tmp_path):
    pts = np.random.default_rng(0).random((7, 3))
    js = corpus.write_entry(tmp_path, pts, {"signature": "containment-qhlab-talk-float32-cube",
                                            "findings": [{"oracle": "containment", "severity": "error",
                                                          "message": "m", "measure": 1.0, "x": 2}]})
    assert js.parent.name == "containment-qhlab-talk-float32-cube"
    assert js.stem == corpus.points_sha1(pts)
    p, meta = corpus.load_entry(js)
    assert np.array_equal(p, pts)
    assert set(corpus.ENTRY_KEYS) <= set(meta)
    assert meta["findings"] == [{"oracle": "containment", "severity": "error", "message": "m", "measure": 1.0}]
    assert meta["replay"].startswith(".venv/bin/qhlab replay ") and meta["replay"].endswith(js.name)
    assert not list(tmp_path.rglob(".*tmp"))  # no temp files left behind


def test_list_entries_skips_superseded_originals(tmp_path):
    a = np.random.default_rng(1).random((9, 3))
    o = corpus.write_entry(tmp_path, a, {"signature": "s"})
    m = corpus.write_entry(tmp_path, a[:2], {"signature": "s", "minimized_from": corpus.points_sha1(a)})
    assert corpus.list_entries(tmp_path) == [m]
    assert sorted(corpus.list_entries(tmp_path, include_superseded=True)) == sorted([o, m])


def test_bad_entries_raise_value_error(tmp_path):
    bad = tmp_path / "x.json"
    bad.write_text("{not json")
    with pytest.raises(ValueError, match="x.json"):
        corpus.load_entry(bad)
    (tmp_path / "y.json").write_text(json.dumps({"points": [[1, 2]]}))
    with pytest.raises(ValueError, match="shape"):
        corpus.load_entry(tmp_path / "y.json")
    with pytest.raises(ValueError, match="no such"):
        corpus.list_entries(tmp_path / "missing")


def test_import_public_keeps_provenance_verbatim(tmp_path):
    [js] = corpus.import_public(FIX, tmp_path)
    raw = json.loads((FIX / "tetra_centroid.json").read_text())
    pts, meta = corpus.load_entry(js)
    assert np.array_equal(pts, np.asarray(raw["points"], float))
    for k, v in raw.items():
        if k != "points":
            assert meta[k] == v
    assert meta["signature"] == "public-tetra_centroid" and meta["findings"] == []


def test_keep_copies_entry_and_original_with_new_replay_path(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(corpus, "repo_root", lambda: tmp_path)  # tmp_path plays the checkout
    a = np.random.default_rng(2).random((9, 3))
    corpus.write_entry("runs/x/corpus", a, {"signature": "s", "role": "original"})
    m = corpus.write_entry("runs/x/corpus", a[:3], {"signature": "s", "role": "minimized",
                                                   "minimized_from": corpus.points_sha1(a)})
    [kept] = corpus.keep([m], "corpus")
    assert kept == Path("corpus/s") / m.name
    meta = corpus.load_entry(kept)[1]
    assert meta["replay"] == f".venv/bin/qhlab replay corpus/s/{m.name}"
    assert (Path("corpus/s") / f"{corpus.points_sha1(a)}.npy").exists()
    assert corpus.list_entries("corpus") == [kept]
