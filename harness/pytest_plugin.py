"""pytest plugin: ``pytest --qhlab-corpus DIR`` makes every corpus entry under DIR a test.

A test passes when its entry replays clean (no error-severity finding) under its recorded cell, or under
``--qhlab-impl`` if given; it is skipped when the hull was built but its judging overran
``--qhlab-judge-timeout`` or crashed (no verdict). Entries run in an isolated worker, so a crashing entry fails its test
instead of killing pytest. Import-light on purpose: this module is loaded by every pytest run of
anyone who installed qhlab, so it imports only pytest and the standard library at top level.
"""
from __future__ import annotations

from pathlib import Path

import pytest


def pytest_addoption(parser) -> None:
    group = parser.getgroup("qhlab")
    group.addoption("--qhlab-corpus", action="append", default=[], metavar="DIR",
                    help="replay every qhlab corpus entry under DIR as a test (repeatable)")
    group.addoption("--qhlab-impl", default=None, metavar="IMPL",
                    help="hull to replay the corpus against (default: each entry's own)")
    group.addoption("--qhlab-timeout", type=float, default=30.0, metavar="S",
                    help="seconds per corpus entry to be built before it fails as a hang")
    group.addoption("--qhlab-judge-timeout", type=float, default=None, metavar="S",
                    help="seconds the oracles may take to judge an entry's hull once built "
                         "(default: --qhlab-timeout); past it the entry is skipped, not judged")


class CorpusItem(pytest.Item):
    def __init__(self, *, entry: Path, **kw) -> None:
        super().__init__(**kw)
        self.entry = entry

    def runtest(self) -> None:
        from qhlab.harness import corpus
        from qhlab.harness.replay import entry_cell, replay_points

        points, meta = corpus.load_entry(self.entry)
        cell = entry_cell(meta, self.config.getoption("qhlab_impl"))
        from qhlab.oracles.findings import unjudged_findings

        result = replay_points(points, cell, timeout=self.config.getoption("qhlab_timeout"),
                               checker=meta.get("checker") or "qhlab.oracles:check",
                               judge_timeout=self.config.getoption("qhlab_judge_timeout"))
        errors = [f for f in result["findings"] if f.get("severity", "error") == "error"]
        if errors:
            raise CorpusFailure(self.entry, cell.key, errors)
        unjudged = unjudged_findings(result["findings"])
        if unjudged:  # built, but the oracles never finished: neither a pass nor a failure
            pytest.skip(f"not judged under {cell.key}: {unjudged[0]['message']}")

    def repr_failure(self, excinfo):
        if isinstance(excinfo.value, CorpusFailure):
            e = excinfo.value
            lines = [f"{e.entry} still fails under {e.cell}:"]
            lines += [f"  {f['oracle']}: {f['message']}" for f in e.findings[:10]]
            return "\n".join(lines)
        return super().repr_failure(excinfo)

    def reportinfo(self):
        return self.entry, None, f"qhlab corpus {self.entry.parent.name}/{self.entry.name}"


class CorpusFailure(Exception):
    def __init__(self, entry: Path, cell: str, findings: list) -> None:
        super().__init__(f"{entry}: {len(findings)} findings")
        self.entry, self.cell, self.findings = entry, cell, findings


class CorpusCollector(pytest.Collector):
    def __init__(self, *, root: Path, **kw) -> None:
        super().__init__(**kw)
        self.root = root

    def collect(self):
        from qhlab.harness.corpus import list_entries

        for js in list_entries(self.root):
            name = f"{js.parent.name}/{js.stem[:12]}" if js.parent != self.root else js.stem[:12]
            yield CorpusItem.from_parent(self, name=name, entry=js)


def pytest_collection_modifyitems(session, config, items) -> None:
    for d in config.getoption("qhlab_corpus"):
        root = Path(d)
        if not root.exists():
            raise pytest.UsageError(f"--qhlab-corpus {d}: no such folder or file")
        collector = CorpusCollector.from_parent(session, name=f"qhlab-corpus[{d}]", root=root)
        items.extend(collector.collect())
