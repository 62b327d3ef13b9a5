"""``qhlab``: the command line (typer). Each command is a thin layer over a Python API:
``fuzz`` -> ``campaign.run_campaign``, ``replay`` -> ``replay.replay``, ``minimize`` ->
``shrink.minimize_isolated``; ``show`` and ``list`` only read.
"""
from __future__ import annotations

import json
import os
import sys
import time
from pathlib import Path
from typing import List, Optional

import typer
from rich.console import Console
from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn
from rich.table import Table


# Options every campaign command shares (one definition, one help text).
EXECUTOR_OPTION = typer.Option("local", help="Where hulls run: local (worker processes here) or "
                               "dask (a distributed cluster; see --scheduler).")
SCHEDULER_OPTION = typer.Option(None, help="Dask scheduler address (tcp://host:8786); without one, "
                                "--executor dask starts a LocalCluster of --jobs workers.")
REPORT_OPTION = typer.Option(True, help="Write OUT/report.html at the end.")
SELF_CHECK_OPTION = typer.Option(True, "--self-check/--no-self-check",
                                 help="A build that ends with status 'failed' (the hull's own "
                                 "self-check tripped, no hull) is a self_check finding: stored, "
                                 "shrunk and replayed like any break. --no-self-check only counts it.")
# --timeout bounds a task until its hull is built; this bounds the judging after it (pool.py)
JUDGE_TIMEOUT_OPTION = typer.Option(None, "--judge-timeout", metavar="SECONDS",
                                    help="Seconds the oracles (and quality measures) may take to "
                                    "judge a hull once it is built; past it the worker is "
                                    "replaced and the task is a judge_timeout warning: the hull "
                                    "was not judged, and is not blamed. Default: --timeout.")

app = typer.Typer(add_completion=False, no_args_is_help=True,
                  help="quickhull-lab: fuzz 3D Quickhull, shrink failures, keep and replay a corpus.")
console = Console() if sys.stdout.isatty() else Console(width=160)

STRATEGIES_FALLBACK = ["talk", "qhull", "extent", "scaled", "absolute", "margin", "exact"]
PRECISIONS_FALLBACK = ["float32", "float64"]
IMPLS = ["qhlab", "qhull", "manifold3d", "cgal", "user:MODULE:FUNCTION"]


def _strategies() -> tuple[list[str], list[str]]:
    try:
        from qhlab.hull_impl import PRECISIONS, STRATEGIES

        return list(STRATEGIES), list(PRECISIONS)
    except ImportError:
        return STRATEGIES_FALLBACK, PRECISIONS_FALLBACK


def _cells(impls: list[str], strategies: list[str], precisions: list[str], tolerance):
    from qhlab.harness.cells import Cell

    cells = []
    for impl in impls:
        if impl == "qhlab":
            cells += [Cell("qhlab", s, p, tolerance) for s in strategies for p in precisions]
        else:
            cells.append(Cell(impl, "-", "-"))
    return cells


def _sigterm_as_interrupt() -> None:
    """SIGTERM ends a campaign like Ctrl-C: workers stopped, summary written, resumable."""
    import signal

    def handler(signum, frame):
        raise KeyboardInterrupt

    signal.signal(signal.SIGTERM, handler)


def _run_with_progress(cfg, title: str, run=None):
    from qhlab.harness.campaign import run_campaign

    run = run or run_campaign
    _sigterm_as_interrupt()

    columns = [TextColumn("[bold]{task.description}"), BarColumn(), TextColumn("{task.fields[info]}"),
               TimeElapsedColumn()]
    with Progress(*columns, console=console, transient=False, disable=not console.is_terminal) as prog:
        total = cfg.cases if cfg.cases is not None and not cfg.seconds else cfg.seconds
        task = prog.add_task(title, total=total, info="starting workers")

        def update(s: dict) -> None:
            done = s["next_index"] if total == cfg.cases else min(s["elapsed"], cfg.seconds)
            prog.update(task, completed=done,
                        info=f"cases {s['cases']} · findings {s['findings']} · new signatures "
                             f"{len(s['new'])} · shrinking {s['shrinking']} · respawns {s['respawns']}")

        return run(cfg, on_progress=update)


def _summary_table(summary: dict, title: str) -> Table:
    t = Table(title=title)
    for col in ("signature", "oracle", "findings", "new", "corpus entries"):
        t.add_column(col)
    for sig, d in sorted(summary.get("by_signature", {}).items()):
        t.add_row(sig, d["oracle"], str(d["count"]), "yes" if d["new"] else "", str(len(d["corpus"])))
    t.caption = (f"{summary['cases']} cases · {summary['tasks']} runs · {summary['findings']} findings · "
                 f"{summary['signatures']} signatures · {summary['seconds']:.1f} s · seed {summary['seed']}")
    if summary.get("unjudged"):  # built but not judged (judge timeout or crash): warnings
        t.caption += f" · {summary['unjudged']} not judged"
    return t


def _extend_path() -> None:
    """Like ``python -m``: the current folder is importable (for ``user:`` hulls)."""
    if os.getcwd() not in sys.path:
        sys.path.insert(0, os.getcwd())


@app.command()
def fuzz(
    seconds: float = typer.Option(60.0, help="Budget in seconds for drawing new cases; shrinking "
                                  "of the last new signatures may run up to --shrink-seconds past it."),
    jobs: int = typer.Option(2, help="Worker processes (each runs one hull at a time)."),
    seed: int = typer.Option(1, help="Campaign seed: case i of seed K is the same on any machine."),
    out: Path = typer.Option(..., help="Run folder; rerunning with the same folder resumes it."),
    impl: List[str] = typer.Option(["qhlab"], help="Hull to test: qhlab, qhull, manifold3d, cgal or "
                                   "user:MODULE:FUNCTION (repeat to test several)."),
    generator: List[str] = typer.Option([], help="Generator family to draw from (repeat; default: all)."),
    strategy: List[str] = typer.Option(["talk"], help="Epsilon strategy for --impl qhlab (repeat)."),
    precision: List[str] = typer.Option(["float32"], help="float32 or float64 for --impl qhlab (repeat)."),
    tolerance: Optional[float] = typer.Option(None, help="Tolerance for the absolute/margin strategies."),
    cases: Optional[int] = typer.Option(None, help="Stop after this many cases (default: time only)."),
    timeout: float = typer.Option(10.0, help="Seconds one hull may take to be built before it is "
                                  "a hang finding and its worker is replaced (judging after the "
                                  "build: --judge-timeout)."),
    judge_timeout: Optional[float] = JUDGE_TIMEOUT_OPTION,
    shrink: bool = typer.Option(True, help="Minimize every new signature."),
    shrink_seconds: float = typer.Option(20.0, help="Time bound for shrinking one signature."),
    known: List[Path] = typer.Option([], help="Corpus whose signatures are not new (repeat)."),
    case_source: str = typer.Option("qhlab.generators.cases:draw_case",
                                    help="MODULE:FUNCTION(seed, index, families) -> case."),
    checker: str = typer.Option("qhlab.oracles:check", help="MODULE:FUNCTION judging a hull."),
    self_check: bool = SELF_CHECK_OPTION,
    executor: str = EXECUTOR_OPTION,
    scheduler: Optional[str] = SCHEDULER_OPTION,
    report: bool = REPORT_OPTION,
) -> None:
    """Run a fuzz campaign: draw cases, build hulls in isolated workers, judge, shrink, store."""
    from qhlab.harness.campaign import CampaignConfig

    _extend_path()
    try:
        cfg = CampaignConfig(out=out, seed=seed, seconds=seconds, cases=cases, jobs=jobs,
                             cells=_cells(impl, strategy, precision, tolerance),
                             generators=list(generator) or None, timeout=timeout,
                             judge_timeout=judge_timeout, shrink=shrink,
                             shrink_seconds=shrink_seconds, case_source=case_source,
                             checker=checker, self_check=self_check, known=list(known), report=report,
                             sys_path=[os.getcwd()], executor=executor, scheduler=scheduler)
        result = _run_with_progress(cfg, "fuzz")
    except ValueError as e:
        console.print(f"[red]error:[/red] {e}")
        raise typer.Exit(2)
    console.print(_summary_table(result.summary, f"qhlab fuzz → {out}"))
    if result.summary.get("interrupted"):
        console.print(f"[yellow]interrupted; rerun with the same --out {out} to resume[/yellow]")
    if result.report:
        console.print(f"report: {result.report}")


@app.command()
def mutants(
    seconds_per_mutant: float = typer.Option(60.0, help="Case-drawing budget of each mutant's "
                                             "campaign (it stops earlier at the first detection)."),
    jobs: int = typer.Option(2, help="Worker processes."),
    seed: int = typer.Option(1, help="Campaign seed: every mutant is judged on the same cases."),
    out: Path = typer.Option(..., help="Run folder (mutants.json, summary.json, corpus/, report.html, "
                             "runs/<mutant>/); rerunning keeps the mutants already recorded."),
    mutant: List[str] = typer.Option([], help="Mutant to run (repeat; default: every one the hull has)."),
    impl: str = typer.Option("qhlab", help="Hull with mutants: qhlab or user:MODULE:FUNCTION "
                             "(whose MODULE.MUTANTS lists them)."),
    strategy: str = typer.Option("talk", help="Epsilon strategy (qhlab)."),
    precision: str = typer.Option("float32", help="float32 or float64 (qhlab)."),
    tolerance: Optional[float] = typer.Option(None, help="Tolerance for the absolute/margin strategies."),
    generator: List[str] = typer.Option([], help="Generator family to draw from (repeat; default: all)."),
    timeout: float = typer.Option(10.0, help="Seconds one hull may take to be built before it is "
                                  "a hang finding (judging after the build: --judge-timeout)."),
    judge_timeout: Optional[float] = JUDGE_TIMEOUT_OPTION,
    shrink: bool = typer.Option(True, help="Minimize each detecting case."),
    shrink_seconds: float = typer.Option(10.0, help="Time bound for shrinking one detecting case."),
    case_source: str = typer.Option("qhlab.generators.cases:draw_case",
                                    help="MODULE:FUNCTION(seed, index, families) -> case."),
    checker: str = typer.Option("qhlab.oracles:check", help="MODULE:FUNCTION judging a hull."),
    self_check: bool = typer.Option(True, help="With the default checker, a hull status "
                                    "'failed' (its own self-check tripped) is a self_check finding."),
    fail_undetected: bool = typer.Option(False, help="Also exit 1 when a mutant goes undetected."),
    executor: str = EXECUTOR_OPTION,
    scheduler: Optional[str] = SCHEDULER_OPTION,
    report: bool = REPORT_OPTION,
) -> None:
    """Detection power: a campaign per planted bug until its first finding; the unmutated hull
    runs the same cases and must stay clean (else exit 1)."""
    from qhlab.harness.mutants import MutantsConfig, run_mutants

    _extend_path()
    _sigterm_as_interrupt()
    cfg = MutantsConfig(out=out, seconds_per_mutant=seconds_per_mutant, jobs=jobs, seed=seed,
                        mutants=list(mutant) or None, impl=impl, strategy=strategy,
                        precision=precision, tolerance=tolerance,
                        generators=list(generator) or None, timeout=timeout,
                        judge_timeout=judge_timeout, shrink=shrink,
                        shrink_seconds=shrink_seconds, case_source=case_source, checker=checker,
                        self_check=self_check, report=report, sys_path=[os.getcwd()],
                        executor=executor, scheduler=scheduler)

    def line(o) -> None:
        if o.detected:
            console.print(f"  {o.mutant:32s} [green]detected[/green] in {o.seconds_to_detect:7.2f} s "
                          f"({o.cases_run} cases) by {o.oracle}")
        else:
            console.print(f"  {o.mutant:32s} [yellow]NOT detected[/yellow] in {o.cases_run} cases")
        if o.unmutated_findings:
            console.print(f"  {'':32s} [bold red]the unmutated hull failed {o.unmutated_findings} "
                          f"time(s): {', '.join(o.unmutated_signatures)}[/bold red]")

    try:
        result = run_mutants(cfg, on_outcome=line)
    except ValueError as e:
        console.print(f"[red]error:[/red] {e}")
        raise typer.Exit(2)
    t = Table(title=f"qhlab mutants → {out}")
    for col in ("mutant", "detected", "seconds to detect", "oracle", "cases", "case"):
        t.add_column(col)
    for m, o in result.outcomes.items():
        t.add_row(m, "yes" if o.detected else "[yellow]NO[/yellow]",
                  f"{o.seconds_to_detect:.2f}" if o.detected else "–", o.oracle or "–",
                  str(o.cases_run), o.case or "–")
    s = result.summary
    t.caption = (f"{s['detected']}/{s['mutants']} detected · {s['cases']} cases · "
                 f"{s['seconds']:.1f} s · seed {s['seed']}")
    console.print(t)
    if result.report:
        console.print(f"report: {result.report}")
    if s.get("interrupted"):
        console.print(f"[yellow]interrupted; rerun with the same --out {out} to go on[/yellow]")
    if result.unmutated_findings:
        console.print(f"[bold red]FAIL: the unmutated hull had {result.unmutated_findings} "
                      f"finding(s) on the mutants' cases: "
                      f"{', '.join(s['unmutated']['signatures'])}[/bold red]")
        raise typer.Exit(1)
    if fail_undetected and result.undetected:
        console.print(f"[red]undetected: {', '.join(result.undetected)}[/red]")
        raise typer.Exit(1)


@app.command()
def compare(
    seconds: float = typer.Option(60.0, help="Budget in seconds for drawing new cases."),
    jobs: int = typer.Option(2, help="Worker processes."),
    seed: int = typer.Option(1, help="Campaign seed (case i of seed K is the same anywhere)."),
    out: Path = typer.Option(..., help="Run folder (compare.json, results.sqlite, report.html); "
                             "rerunning with the same folder resumes it."),
    strategy: List[str] = typer.Option([], help="Epsilon strategy to compare (repeat; default all)."),
    precision: List[str] = typer.Option(["float32"], help="float32 and/or float64 (repeat)."),
    tolerance: Optional[float] = typer.Option(None, help="Tolerance for absolute/margin."),
    generator: List[str] = typer.Option([], help="Generator family (repeat; default all)."),
    cases: Optional[int] = typer.Option(None, help="Stop after this many cases."),
    timeout: float = typer.Option(20.0, help="Seconds per hull to be built before it is a hang "
                                  "finding (judging and quality after the build: "
                                  "--judge-timeout)."),
    judge_timeout: Optional[float] = JUDGE_TIMEOUT_OPTION,
    shrink: bool = typer.Option(True, help="Minimize every new signature."),
    shrink_seconds: float = typer.Option(10.0, help="Time bound for shrinking one signature."),
    self_check: bool = SELF_CHECK_OPTION,
    executor: str = EXECUTOR_OPTION,
    scheduler: Optional[str] = SCHEDULER_OPTION,
    report: bool = REPORT_OPTION,
) -> None:
    """Run every case under every strategy × precision: failure rates (Wilson CI), quality, speed."""
    from qhlab.harness.campaign import CampaignConfig
    from qhlab.harness.compare import compare_cells, run_compare

    _extend_path()
    try:
        cells = compare_cells(list(strategy) or _strategies()[0], list(precision), tolerance)
        cfg = CampaignConfig(out=out, seed=seed, seconds=seconds, cases=cases, jobs=jobs,
                             cells=cells, generators=list(generator) or None, timeout=timeout,
                             judge_timeout=judge_timeout, shrink=shrink, shrink_seconds=shrink_seconds,
                             self_check=self_check, report=report,
                             sys_path=[os.getcwd()], executor=executor, scheduler=scheduler)
        result, data = _run_with_progress(cfg, "compare", run=lambda c, on_progress: run_compare(c, on_progress))
    except ValueError as e:
        console.print(f"[red]error:[/red] {e}")
        raise typer.Exit(2)
    t = Table(title=f"qhlab compare → {out} ({data['cases']} cases per cell)")
    for col in ("cell", "failed", "rate [95% CI]", "top oracles", "crash", "hang", "ms/case",
                "µs/point", "containment ε (max)", "volume err (mean)"):
        t.add_column(col)
    for label, c in data["strategies"].items():
        r = c["rates"]["any"]
        top = sorted(((k, v) for k, v in c["failures"].items()), key=lambda kv: -kv[1])[:3]
        q = c["quality"]
        t.add_row(label, str(c["failed_cases"]),
                  f"{r['rate']:.1%} [{r['lo']:.1%}, {r['hi']:.1%}]" if r else "-",
                  ", ".join(f"{k} {v}" for k, v in top), str(c["crashes"]), str(c["hangs"]),
                  f"{1e3 * c['seconds_per_case']:.2f}" if c["seconds_per_case"] else "-",
                  f"{1e6 * c['seconds_per_point']:.3f}" if c["seconds_per_point"] else "-",
                  f"{q['containment_eps']['max']:.3g}" if "containment_eps" in q else "-",
                  f"{q['volume_rel_err']['mean']:.3g}" if "volume_rel_err" in q else "-")
    console.print(t)
    if result.report:
        console.print(f"report: {result.report}")


@app.command()
def leaderboard(
    seconds: float = typer.Option(60.0, help="Budget in seconds for drawing new cases."),
    impl: List[str] = typer.Option([], help="Hull to rank (repeat): qhlab, qhlab:STRATEGY[:PRECISION], "
                                   "qhull, qhull:OPTIONS, manifold3d, cgal, user:MODULE:FUNCTION. "
                                   "Default: qhlab qhull manifold3d cgal."),
    jobs: int = typer.Option(2, help="Worker processes."),
    seed: int = typer.Option(1, help="Campaign seed (case i of seed K is the same anywhere)."),
    cases: Optional[int] = typer.Option(None, help="Stop after this many cases."),
    out: Path = typer.Option(..., help="Run folder (leaderboard.json, results.sqlite, report.html); "
                             "rerunning with the same folder resumes it."),
    strategy: str = typer.Option("talk", help="Epsilon strategy for a bare --impl qhlab."),
    precision: str = typer.Option("float64", help="Precision for a bare --impl qhlab (peers are float64)."),
    tolerance: Optional[float] = typer.Option(None, help="Tolerance for absolute/margin (qhlab)."),
    generator: List[str] = typer.Option([], help="Generator family (repeat; default all)."),
    timeout: float = typer.Option(10.0, help="Seconds per hull to be built before it is a hang "
                                  "(judging after the build: --judge-timeout)."),
    judge_timeout: Optional[float] = JUDGE_TIMEOUT_OPTION,
    shrink: bool = typer.Option(True, help="Minimize every new signature."),
    shrink_seconds: float = typer.Option(10.0, help="Time bound for shrinking one signature."),
    quality: bool = typer.Option(False, help="Also record quality measures (exact-hull distances, "
                                 "volume error); slower."),
    self_check: bool = SELF_CHECK_OPTION,
    executor: str = EXECUTOR_OPTION,
    scheduler: Optional[str] = SCHEDULER_OPTION,
    report: bool = REPORT_OPTION,
) -> None:
    """Run identical cases on several hull libraries, judged by the same oracles: a table of who
    fails what (failure rate per oracle, crashes, hangs, errors, speed)."""
    from qhlab.harness.campaign import CampaignConfig
    from qhlab.harness.leaderboard import leaderboard_cells, run_leaderboard

    _extend_path()
    try:
        names = leaderboard_cells(list(impl), strategy, precision, tolerance)
        cfg = CampaignConfig(out=out, seed=seed, seconds=seconds, cases=cases, jobs=jobs,
                             cells=list(names.values()), generators=list(generator) or None,
                             timeout=timeout, judge_timeout=judge_timeout, shrink=shrink,
                             shrink_seconds=shrink_seconds, quality=quality, self_check=self_check,
                             report=report, sys_path=[os.getcwd()],
                             executor=executor, scheduler=scheduler)
        result, data = _run_with_progress(
            cfg, "leaderboard", run=lambda c, on_progress: run_leaderboard(c, names, on_progress))
    except ValueError as e:
        console.print(f"[red]error:[/red] {e}")
        raise typer.Exit(2)
    t = Table(title=f"qhlab leaderboard → {out} ({data['cases']} identical cases per hull)"
              if data["identical_inputs"] else f"qhlab leaderboard → {out} (case sets differ!)")
    for col in ("impl", "failed", "rate [95% CI]", "top oracles", "crash", "hang", "error",
                "ms/case", "µs/point", f"× {data['speed_reference']}"):
        t.add_column(col)
    for name, c in data["impls"].items():
        r = c["rates"]["any"]
        top = sorted(c["failures"].items(), key=lambda kv: -kv[1])[:3]
        t.add_row(name, str(c["failed_cases"]),
                  f"{r['rate']:.1%} [{r['lo']:.1%}, {r['hi']:.1%}]" if r else "-",
                  ", ".join(f"{k} {v}" for k, v in top), str(c["crashes"]), str(c["hangs"]),
                  str(c["errors"]),
                  f"{1e3 * c['seconds_per_case']:.2f}" if c["seconds_per_case"] else "-",
                  f"{1e6 * c['seconds_per_point']:.3f}" if c["seconds_per_point"] else "-",
                  f"{c['speed_ratio']:.2f}" if c["speed_ratio"] else "-")
    console.print(t)
    if result.report:
        console.print(f"report: {result.report}")


@app.command()
def replay(
    corpus: List[Path] = typer.Argument(..., help="Corpus folders or entry .json files."),
    impl: Optional[str] = typer.Option(None, help="Replay against this hull instead of each entry's own."),
    strategy: Optional[str] = typer.Option(None, help="Override the entries' epsilon strategy (qhlab)."),
    precision: Optional[str] = typer.Option(None, help="Override the entries' precision (qhlab)."),
    jobs: int = typer.Option(1, help="Worker processes."),
    timeout: float = typer.Option(30.0, help="Seconds per entry to be built before it counts as "
                                  "a hang (judging after the build: --judge-timeout)."),
    judge_timeout: Optional[float] = JUDGE_TIMEOUT_OPTION,
    all_entries: bool = typer.Option(False, "--all", help="Also replay originals that have a "
                                     "minimized case beside them."),
    executor: str = EXECUTOR_OPTION,
    scheduler: Optional[str] = SCHEDULER_OPTION,
) -> None:
    """Re-run corpus entries, each in an isolated worker (a crash or hang is that entry's
    outcome); print still-failing / fixed / not judged (built, but judging overran
    --judge-timeout or crashed); exit 1 if any still fails."""
    from qhlab.harness.replay import replay as run_replay
    from qhlab.oracles.findings import unjudged_findings

    _extend_path()
    t = Table(title="qhlab replay")
    for col in ("entry", "cell", "points", "result", "oracles"):
        t.add_column(col)
    try:
        outcomes = run_replay(list(corpus), impl=impl, strategy=strategy, precision=precision,
                              jobs=jobs, timeout=timeout, include_superseded=all_entries,
                              executor=executor, scheduler=scheduler,
                              judge_timeout=judge_timeout)
    except ValueError as e:
        console.print(f"[red]error:[/red] {e}")
        raise typer.Exit(2)
    def verdict(o) -> str:
        if o.fixed:
            return "[green]fixed[/green]"
        if not o.still_failing:  # built, but judging overran or crashed: no verdict either way
            return "[yellow]not judged[/yellow]"
        if o.same_defect:  # the entry's oracle and recorded kind (public entries: any failure)
            return "[red]still failing[/red]"
        # another oracle or another kind of the same one (a coplanar edge where a reflex corner
        # was recorded; an import error on another machine): failing, but not as recorded
        return "[red]still failing[/red] [yellow](differently)[/yellow]"

    for o in outcomes:
        t.add_row(str(o.path), o.cell.key, str(o.n_points), verdict(o), ", ".join(o.oracles))
    console.print(t)
    failing = sum(o.still_failing for o in outcomes)
    unjudged = sum(not o.still_failing and o.unjudged for o in outcomes)
    console.print(f"{failing} still failing, {sum(o.fixed for o in outcomes)} fixed"
                  + (f", {unjudged} not judged (try a longer --judge-timeout)" if unjudged else ""))
    for o in outcomes:
        # an unjudged entry has no error to show: its warning says what the judging ran into
        shown = o.errors[:3] if o.still_failing else unjudged_findings(o.findings)[:1]
        for f in shown:
            console.print(f"  {o.path.name}: {f['oracle']}: {f['message']}", markup=False)
    raise typer.Exit(1 if failing else 0)


@app.command()
def minimize(
    case: Path = typer.Argument(..., help="A corpus entry .json (or a .npy of (N,3) points)."),
    impl: Optional[str] = typer.Option(None, help="Hull (default: the entry's own)."),
    strategy: Optional[str] = typer.Option(None, help="Epsilon strategy (qhlab)."),
    precision: Optional[str] = typer.Option(None, help="Precision (qhlab)."),
    oracle: Optional[str] = typer.Option(None, help="Failure to keep (default: the entry's oracle, "
                                         "else the first finding). self_check: shrink while the "
                                         "build ends with status 'failed' (judged by the "
                                         "self-check checker, as qhlab mutants does)."),
    seconds: float = typer.Option(60.0, help="Time bound for shrinking."),
    timeout: float = typer.Option(10.0, help="Seconds per trial to be built before it counts as "
                                  "a hang (judging after the build: --judge-timeout)."),
    judge_timeout: Optional[float] = JUDGE_TIMEOUT_OPTION,
    out: Optional[Path] = typer.Option(None, help="Corpus folder to write into (default: the "
                                       "entry's own corpus)."),
    jobs: int = typer.Option(1, help="Shrink candidates run at once: each shrinking round's "
                             "candidates are tried in order, up to this many in parallel workers, "
                             "and the first that still fails wins, so the result is the same "
                             "for any --jobs (only the trial count grows)."),
    executor: str = typer.Option("local", help="Where the trials run: local (worker processes "
                                 "here) or dask (a distributed cluster; see --scheduler). Every "
                                 "trial is isolated either way, so crash and hang cases shrink."),
    scheduler: Optional[str] = SCHEDULER_OPTION,
) -> None:
    """Shrink one case (delete points, then simplify coordinates) while it still shows the same
    defect: the same oracle, error severity and finding kind."""
    import numpy as np

    from qhlab.harness import corpus as corpus_mod
    from qhlab.harness.campaign import check_run_settings
    from qhlab.harness.cells import signature
    from qhlab.harness.replay import entry_cell, replay_points
    from qhlab.harness.shrink import defect_kind, minimize_isolated, recorded_kind
    from qhlab.oracles.findings import unjudged_findings

    _extend_path()
    try:
        check_run_settings(jobs, timeout, executor, scheduler, judge_timeout)
        if case.suffix == ".npy":
            points, meta = np.load(case, allow_pickle=False).astype(np.float64), {}
        else:
            points, meta = corpus_mod.load_entry(case)
        cell = entry_cell(meta, impl, strategy, precision)
        checker = meta.get("checker")
        if checker is None and oracle == "self_check":
            # a "failed" build is a status, not an oracle finding; the self-check checker adds
            # one, so the shrink keeps builds that still fail (and replay judges the entries so)
            from qhlab.harness.mutants import SELF_CHECK_CHECKER

            checker = SELF_CHECK_CHECKER
        sys_path = [p for p in meta.get("sys_path") or [] if Path(p).is_dir()]
        first = replay_points(points, cell, timeout=timeout, checker=checker or "qhlab.oracles:check",
                              executor=executor, scheduler=scheduler, sys_path=sys_path,
                              judge_timeout=judge_timeout)
        errors = [f for f in first["findings"] if f["severity"] == "error"]
        oracles = [f["oracle"] for f in errors]
        target = oracle or (meta.get("oracle") if meta.get("oracle") in oracles else None) or \
            (oracles[0] if oracles else None)
        if target is None or target not in oracles:
            unjudged = unjudged_findings(first["findings"])
            if unjudged:  # no verdict at all: "does not fail" would be a claim nobody made
                console.print(f"[yellow]{case}: not judged under {cell.key} "
                              f"({unjudged[0]['message']}); try a longer --judge-timeout"
                              "[/yellow]")
            elif first.get("status") == "failed" and target != "self_check":
                console.print(f"[yellow]{case}: no oracle finding under {cell.key}, but the build "
                              "ends 'failed'; shrink that with --oracle self_check[/yellow]")
            else:
                console.print(f"[yellow]{case}: does not fail under {cell.key}; nothing to "
                              "minimize[/yellow]")
            raise typer.Exit(1)
        # the defect to keep: the entry's recorded kind when this run shows it, else the
        # first kind of the target oracle this run shows
        kinds = [defect_kind([f], target) for f in errors if f["oracle"] == target]
        recorded = recorded_kind(meta, target)
        kind = recorded if recorded in kinds else kinds[0]
        best, trials = minimize_isolated(points, cell, target, kind=kind, seconds=seconds,
                                         timeout=timeout, checker=checker, jobs=jobs,
                                         executor=executor, scheduler=scheduler,
                                         sys_path=sys_path, judge_timeout=judge_timeout)
    except ValueError as e:
        console.print(f"[red]error:[/red] {e}")
        raise typer.Exit(2)
    gen = meta.get("generator", "unknown")
    sig = signature(target, cell, gen)
    dest = out or (case.parent.parent if case.suffix == ".json" else Path("corpus"))
    orig_meta = {**meta, **({"checker": checker} if checker else {}),
                 "signature": sig, "impl": cell.impl, "strategy": cell.strategy,
                 "precision": cell.precision, "oracle": target, "faces": first.get("faces"),
                 "findings": [f for f in errors if f["oracle"] == target], "kind": kind,
                 "role": "original"}
    corpus_mod.write_entry(dest, points, orig_meta)
    js = corpus_mod.write_entry(dest, best, {**orig_meta, "role": "minimized",
                                             "minimized_from": corpus_mod.points_sha1(points),
                                             "shrink": {"trials": trials,
                                                        "original_points": len(points),
                                                        "points": len(best)}})
    console.print(f"{len(points)} → {len(best)} points in {trials} trials ({target}, {kind}); "
                  f"wrote {js}")


@app.command()
def show(path: Path = typer.Argument(..., help="A run folder or a corpus entry .json."),
         trace: bool = typer.Option(False, help="For an entry of our hull: rebuild it with "
                                    "trace=True in a child process and print where the hull "
                                    "first broke (the first invalid iteration)."),
         timeout: float = typer.Option(60.0, help="Seconds the --trace rebuild may take.")) -> None:
    """Print a run's summary table, or one corpus entry (findings, points, replay command)."""
    if path.is_dir() and (path / "summary.json").exists():
        console.print(_summary_table(json.loads((path / "summary.json").read_text()), str(path)))
        return
    if path.suffix == ".json" and path.exists():
        from qhlab.harness.corpus import load_entry

        try:
            points, meta = load_entry(path)
        except ValueError as e:
            console.print(f"[red]error:[/red] {e}")
            raise typer.Exit(2)
        t = Table(title=str(path), show_header=False)
        for k in ("signature", "impl", "strategy", "precision", "generator", "params", "seed",
                  "transforms", "minimized_from", "replay", "source", "summary"):
            if k in meta:
                t.add_row(k, json.dumps(meta[k]) if not isinstance(meta[k], str) else meta[k])
        t.add_row("points", f"{len(points)}")
        for f in meta.get("findings", []):
            t.add_row(f["oracle"], str(f.get("message", "")))
        console.print(t)
        if trace:
            _show_trace(points, meta, timeout)
        return
    console.print(f"[red]error:[/red] {path}: neither a run folder (with summary.json) nor an entry .json")
    raise typer.Exit(2)


def _show_trace(points, meta: dict, timeout: float) -> None:
    """The --trace part of ``show``: our hull's build of the entry, iteration by iteration."""
    from qhlab.harness.replay import entry_cell
    from qhlab.harness.tracing import trace_build

    cell = entry_cell(meta)
    if cell.impl != "qhlab" or cell.options:
        console.print(f"[yellow]--trace: the entry's hull is {cell.label}; only our hull (qhlab, "
                      "without mutants) keeps a trace[/yellow]")
        raise typer.Exit(2)
    r = trace_build(points, cell.strategy, cell.precision, cell.tolerance, timeout)
    t = Table(title=f"trace: qhlab {cell.strategy}/{cell.precision}", show_header=False)
    t.add_row("status", f"{r['status']} {r['message']}".strip())
    t.add_row("iterations", f"{r['iterations']} recorded, {r['invalid']} left the hull invalid")
    for name, rec in (("first invalid", r["first_invalid"]), ("last", r["last"])):
        if rec:
            t.add_row(name, f"iteration {rec['iteration']}: eye {rec['eye']}, horizon "
                      f"{rec['horizon']}, {rec['merges']} merges, {rec['repairs']} repairs"
                      + (f": {rec['message']}" if rec["message"] else ""))
    console.print(t)


@app.command()
def report(run_dir: Path = typer.Argument(..., help="A run folder written by fuzz or compare.")) -> None:
    """(Re)write RUN_DIR/report.html (and summary.md) from what the run folder holds."""
    from qhlab.reports import write_report

    try:
        console.print(f"report: {write_report(run_dir)}")
    except ValueError as e:
        console.print(f"[red]error:[/red] {e}")
        raise typer.Exit(2)


@app.command("list")
def list_(what: str = typer.Argument(..., help="generators, strategies, impls, oracles or mutants.")) -> None:
    """List generator families, epsilon strategies (and precisions), hulls, or oracle names."""
    if what == "generators":
        try:
            from qhlab.generators.registry import list_families
        except ImportError:
            console.print("[red]qhlab.generators is not installed[/red]")
            raise typer.Exit(1)
        t = Table(title="generator families")
        for col in ("name", "theme", "degeneracy", "description"):
            t.add_column(col)
        for fam in list_families():
            d = fam.to_dict()
            t.add_row(d["name"], str(d.get("theme", "")), str(d.get("degeneracy", "")),
                      str(d.get("description", "")))
        console.print(t)
    elif what == "strategies":
        s, p = _strategies()
        console.print("strategies: " + ", ".join(s))
        console.print("precisions: " + ", ".join(p))
    elif what == "impls":
        try:
            from qhlab.harness.adapters import list_impls

            impls = list_impls()
        except ImportError:
            impls = {i: "" for i in IMPLS}
        for name, desc in impls.items():
            console.print(f"{name:24s} {desc}", markup=False)
    elif what == "oracles":
        try:
            from qhlab.oracles import ORACLES

            names = list(ORACLES)
        except ImportError:
            names = []
        console.print(", ".join([*names, "crash", "hang", "error"]))
    elif what == "mutants":
        from qhlab.harness.mutants import available_mutants

        try:
            found = available_mutants("qhlab")
        except ValueError as e:
            console.print(f"[red]error:[/red] {e}")
            raise typer.Exit(1)
        for name, doc in found.items():
            console.print(f"{name:22s} {doc}", markup=False)
    else:
        console.print(f"[red]error:[/red] unknown list {what!r}: generators, strategies, impls, "
                      "oracles, mutants")
        raise typer.Exit(2)


@app.command()
def keep(entries: List[Path] = typer.Argument(..., help="Corpus entries or folders (e.g. "
                                             "runs/latest/corpus/<signature>)."),
         corpus: Path = typer.Option(Path("corpus"), help="Corpus to copy them into.")) -> None:
    """Keep findings as regression cases: copy entries (and their originals) into a corpus."""
    from qhlab.harness.corpus import keep as keep_entries

    try:
        for p in keep_entries(list(entries), corpus):
            console.print(str(p))
    except ValueError as e:
        console.print(f"[red]error:[/red] {e}")
        raise typer.Exit(2)


@app.command("import-corpus")
def import_corpus(src: Path = typer.Argument(..., help="Folder of public failure JSON files."),
                  out: Path = typer.Option(Path("corpus"), help="Corpus folder to write.")) -> None:
    """Convert public failure inputs (JSON with points + provenance) into corpus entries."""
    from qhlab.harness.corpus import import_public

    for p in import_public(src, out):
        console.print(str(p))


def main() -> None:
    app()


if __name__ == "__main__":
    main()
