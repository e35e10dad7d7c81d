"""The hard cases of ``benchmarks/hard_cases.py`` with ``scheme=weno5``: the weno5 rows.

The same cases, grids, references and pass criteria (``hard_cases.CASES`` and
``hard_cases.run_case``), with ``scheme=weno5``, ``ssp-rk104`` and the Courant number of
the positivity limiter (cfl 0.22, cfl_max 0.25 <= 6 · 1/24: SSP coefficient times half the
Gauss-Lobatto weight, Zhang & Shu 2010) for every case. Prints one row per
case: for each shallow-water solver, the relative L1 error of h on the finest grid and the
observed order, or FAIL (with why) / refused.

    python benchmarks/hard_cases_weno.py [--markdown PATH] [--cases NAME,...] [--solvers NAME,...]

``--cases`` and ``--solvers`` run some cases or solvers only, so that groups can run side by
side on a loaded machine; with ``--markdown`` naming an existing table, only the cells that
were run are replaced in it (the other cells, and the text below the table, stay).
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))

import hard_cases  # noqa: E402  (the sibling script: its cases and its row logic)

WENO = {"scheme": "weno5", "time_integrator": "ssp-rk104", "cfl": 0.22, "cfl_max": 0.25}


def cell(row: dict) -> str:
    if row["status"] == "refused":
        return "refused"
    if row["status"] != "ok":
        return f"**FAIL** ({row.get('why', '')[:50]})"
    order = "exact" if row["order"] == float("inf") else f"{row['order']:.2f}"
    return f"{row['l1']:.1e} ({order})"


def merge(path: Path, cells: dict) -> str:
    """The Markdown of ``path`` with the cells ``{(case, solver): text}`` replaced.

    Rows are found by their case name in the first column, columns by the header
    ``"<solver> weno5"``; every other line of the file is kept as it is.
    """
    lines = path.read_text().splitlines()
    columns = [c.strip() for c in lines[0].strip("|").split("|")]
    for i, line in enumerate(lines[2:], start=2):
        if not line.startswith("| "):
            break
        fields = [f.strip() for f in line.strip("|").split("|")]
        for (case, solver), text in cells.items():
            if fields[0] == case:
                fields[columns.index(f"{solver} weno5")] = text
        lines[i] = "| " + " | ".join(fields) + " |"
    return "\n".join(lines) + "\n"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--markdown", type=Path,
                        help="also write the table as Markdown (merged into it if it exists)")
    parser.add_argument("--cases", help="comma-separated case names (default: all)")
    parser.add_argument("--solvers", help="comma-separated solver names (default: all)")
    args = parser.parse_args()
    names = args.cases.split(",") if args.cases else [case.name for case in hard_cases.CASES]
    solvers = args.solvers.split(",") if args.solvers else list(hard_cases.SOLVERS)
    unknown = sorted(set(solvers) - set(hard_cases.SOLVERS))
    if unknown:
        parser.error(f"unknown solver(s) {', '.join(unknown)}; "
                     f"the shallow-water solvers are {', '.join(hard_cases.SOLVERS)}")
    fine: dict = {}
    cells: dict = {}
    header = "| case | " + " | ".join(f"{s} weno5" for s in solvers) + " |"
    lines = [header, "|" + "---|" * (len(solvers) + 1)]
    for case in (c for c in hard_cases.CASES if c.name in names):
        weno_case = dataclasses.replace(case, values={**case.values, **WENO})
        rows = [hard_cases.run_case(weno_case, solver, 2, fine) for solver in solvers]
        cells.update({(case.name, r["solver"]): cell(r) for r in rows})
        lines.append(f"| {case.name} | " + " | ".join(cell(r) for r in rows) + " |")
        print(lines[-1], flush=True)
    table = "\n".join(lines)
    if args.markdown and args.markdown.exists():
        args.markdown.write_text(merge(args.markdown, cells))
    elif args.markdown:
        args.markdown.write_text(table + "\n")
    print(table)


if __name__ == "__main__":
    main()
