"""The experiments that run through the Python package (``rlsp reproduce
minigrid``, ``rlsp reproduce nonlinear``): each a module with a ``main``
(``python -m rlsp.experiments.<name> --out DIR``)."""

from __future__ import annotations

import argparse
import csv
import importlib
import os
import sys
from typing import Any, Callable, Dict, List


def write_csv(path: str, rows: List[Dict[str, Any]]) -> None:
    """The rows as CSV, floats with six decimals."""
    with open(path, "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(rows[0]))
        writer.writeheader()
        for r in rows:
            writer.writerow({k: (f"{v:.6f}" if isinstance(v, float) else v) for k, v in r.items()})


def main(argv: Any, doc: str, name: str, needs: str, run: Callable[[str, bool], Any]) -> int:
    """An experiment's command line: ``--out DIR`` (default
    ``results/<name>``) and ``--quiet``; exit status 4, saying so, without
    the package ``needs`` (what ``rlsp reproduce`` reads as skipped)."""
    parser = argparse.ArgumentParser(description=doc.split("\n\n")[0])
    parser.add_argument("--out", default=f"results/{name}")
    parser.add_argument("--quiet", action="store_true")
    args = parser.parse_args(argv)
    try:
        importlib.import_module(needs)
    except ImportError:
        print(f"{needs} is not installed: pip install {needs} (skipped)", file=sys.stderr)
        return 4
    run(args.out, args.quiet)
    return 0


__all__ = ["main", "write_csv"]
