"""Which mutation outcomes still hold for the code as it is now, file by file.

``benchmarks/mutation.py`` records, in each ``--json`` file, the commit it ran at. An outcome
counts for today's code only if the mutated file's code (its AST without docstrings: a
docstring edit does not change a kernel) is the same at that commit and now, and the mutant's
name (file, line, column, operator) is still in today's list. Survivors re-run against tests
added later (the ``verify_*.json`` files) are reported as killed on the second pass when such
a re-run killed them at a commit whose file is the same.

    python benchmarks/mutation_tally.py [EXTRA_RUN.json ...]
"""

from __future__ import annotations

import argparse
import ast
import collections
import glob
import json
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
RESULTS = REPO / "benchmarks" / "results" / "mutation"


def code(source: bytes | None) -> str | None:
    """The module's AST dump with every docstring replaced by ``pass`` (None for no file)."""
    if source is None:
        return None
    tree = ast.parse(source)
    for node in ast.walk(tree):
        body = getattr(node, "body", None)
        if (isinstance(body, list) and body and isinstance(body[0], ast.Expr)
                and isinstance(body[0].value, ast.Constant)
                and isinstance(body[0].value.value, str)):
            body[0] = ast.Pass()
    return ast.dump(tree)


def code_at(commit: str, path: str) -> str | None:
    shown = subprocess.run(["git", "-C", str(REPO), "show", f"{commit}:{path}"],
                           capture_output=True)
    return code(shown.stdout) if shown.returncode == 0 else None


def outcomes(paths, now: dict) -> dict:
    """``{mutant: (status, file name)}`` of the runs whose file is today's, later runs winning."""
    found = {}
    for path in paths:
        run = json.loads(Path(path).read_text())
        same = {p: code_at(run["commit"], p) == now[p] for p in now}
        for row in run["outcomes"]:
            if same.get(row["mutant"].split(":")[0]):
                found[row["mutant"]] = (row["status"], Path(path).name)
    return found


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("extra", nargs="*", help="more --json files of mutation.py runs")
    args = parser.parse_args()
    listing = subprocess.run([sys.executable, str(REPO / "benchmarks" / "mutation.py"), "--list"],
                             capture_output=True, text=True, cwd=REPO).stdout.splitlines()
    mutants = [line.strip() for line in listing if "'" in line and ":" in line]
    now = {p: code((REPO / p).read_bytes()) for p in sorted({m.split(":")[0] for m in mutants})}
    first = outcomes(sorted(glob.glob(str(RESULTS / "run*.json"))) + args.extra, now)
    second = {m: s for m, s in outcomes(sorted(glob.glob(str(RESULTS / "verify*.json"))),
                                        now).items() if s[0].startswith("killed")}
    per_file = collections.defaultdict(collections.Counter)
    for mutant in mutants:
        counts = per_file[mutant.split(":")[0]]
        counts["mutants"] += 1
        if mutant in first:
            counts["run"] += 1
            counts[first[mutant][0]] += 1
            counts["killed later"] += first[mutant][0] == "survived" and mutant in second
    print("| file | mutants | run | killed | timeout | survived | killed by later tests |")
    print("|---|---|---|---|---|---|---|")
    total = collections.Counter()
    for path, counts in per_file.items():
        total.update(counts)
        print(f"| {path} | {counts['mutants']} | {counts['run']} | {counts['killed']} | "
              f"{counts['killed (timeout)']} | {counts['survived']} | {counts['killed later']} |")
    killed = total["killed"] + total["killed (timeout)"]
    later = killed + total["killed later"]
    run = max(total["run"], 1)
    print(f"\n{total['run']} of {total['mutants']} mutants run on today's code "
          f"({total['run'] / total['mutants']:.1%}); killed on the first pass {killed} "
          f"({killed / run:.1%}), with later tests {later} ({later / run:.1%}).")
    print("Survivors still alive:")
    for mutant, (status, name) in first.items():
        if status == "survived" and mutant not in second and mutant in mutants:
            print(f"- {mutant} ({name})")


if __name__ == "__main__":
    main()
