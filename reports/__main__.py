"""``python -m qhlab.reports RUN_DIR [--history PATH|--no-history]``: (re)write a run's report."""
from __future__ import annotations

import argparse
import sys

from .render import write_report


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m qhlab.reports", description=__doc__)
    ap.add_argument("run_dir")
    g = ap.add_mutually_exclusive_group()
    g.add_argument("--history", help="history database (default: runs/history.sqlite beside RUN_DIR)")
    g.add_argument("--no-history", action="store_true", help="do not append this run to a history")
    a = ap.parse_args(argv)
    try:
        out = write_report(a.run_dir, history=False if a.no_history else a.history)
    except ValueError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    print(out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
