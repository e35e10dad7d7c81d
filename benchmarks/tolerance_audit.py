"""List the tolerance assertions of tests/*.py whose function names no source for them.

A *tolerance assertion* is a call with a numeric ``rel=``, ``abs=``, ``atol=``, ``rtol=`` or
``decimal=`` keyword (``pytest.approx``, ``np.testing.assert_allclose``,
``assert_array_almost_equal``, ``np.isclose``, ``math.isclose`` ...), or an ``assert`` that
compares with a float literal (``err < 1e-3``, ``abs(x - y) <= 0.01``). Integer literals and
``0.0`` are not tolerances (counts, signs, exact zeros).

A function *names a source* when its docstring, a comment inside it, among its decorators or
in the comment block just above it contains one of :data:`SOURCE_WORDS`: an exact solution,
a conservation law, a round-off bound, a published value with reference, a regression value
with its commit (a 7-40 digit hexadecimal commit id), a derived bound, a property.
This is a keyword check, so it finds the functions with no stated source at all; whether a
stated source is right is for the reader.

    python benchmarks/tolerance_audit.py            # the list, then the count
    python benchmarks/tolerance_audit.py --count    # the count only
"""

from __future__ import annotations

import argparse
import ast
import io
import re
import sys
import tokenize
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
TOLERANCE_KEYWORDS = {"rel", "abs", "atol", "rtol", "decimal"}
#: The comparing calls (a solver's own rtol, e.g. brentq's or solve_ivp's, is not a tolerance
#: of an assertion).
COMPARING = {"approx", "assert_allclose", "assert_array_almost_equal", "assert_almost_equal",
             "isclose", "allclose"}
SOURCE_WORDS = re.compile(
    r"exact|conserv|round-?off|rounding|machine epsilon|\bulp|published|reference|"
    r"regression|pinned|recorded|measured|commit|\b[0-9a-f]{7,40}\b|derived|bound|"
    r"theor|analytic|observed order|truncation|toro|leveque|george|stoker|ritter|mangeney|"
    r"pouliquen|thacker|swashes|audusse|einfeldt|harten|\b(19|20)\d\d\b|identity|"
    r"bitwise|bit-for-bit|property",
    re.IGNORECASE)


def _is_tolerance_number(node: ast.AST) -> bool:
    if isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.USub):
        node = node.operand
    return (isinstance(node, ast.Constant) and isinstance(node.value, float)
            and node.value != 0.0)


def _name(func: ast.AST) -> str:
    return func.attr if isinstance(func, ast.Attribute) else getattr(func, "id", "")


def _tolerances(func: ast.AST):
    """(line, text) of each tolerance assertion directly in ``func`` (not in nested defs)."""
    for node in ast.walk(func):
        if isinstance(node, ast.Call) and _name(node.func) in COMPARING:
            for kw in node.keywords:
                if kw.arg in TOLERANCE_KEYWORDS and not (
                        isinstance(kw.value, ast.Constant) and kw.value.value in (0, 0.0)):
                    yield node.lineno, f"{kw.arg}={ast.unparse(kw.value)}"
        elif isinstance(node, ast.Assert):
            for sub in ast.walk(node.test):
                if isinstance(sub, ast.Compare) and any(
                        isinstance(op, (ast.Lt, ast.LtE, ast.Gt, ast.GtE)) for op in sub.ops):
                    if any(_is_tolerance_number(c) for c in [sub.left, *sub.comparators]):
                        yield node.lineno, ast.unparse(sub)[:70]


def _comments(source: str) -> dict[int, str]:
    out = {}
    for tok in tokenize.generate_tokens(io.StringIO(source).readline):
        if tok.type == tokenize.COMMENT:
            out[tok.start[0]] = tok.string
    return out


def audit(path: Path) -> list[tuple[str, int, str]]:
    """The unsourced tolerance assertions of one file: (function, line, what)."""
    source = path.read_text()
    tree = ast.parse(source)
    comments = _comments(source)
    found = []
    for func in ast.walk(tree):
        if not isinstance(func, (ast.FunctionDef, ast.AsyncFunctionDef)):
            continue
        hits = list(_tolerances(func))
        if not hits:
            continue
        first = min([func.lineno, *(d.lineno for d in func.decorator_list)])
        while first - 1 in comments:  # the comment block just above the function
            first -= 1
        text = (ast.get_docstring(func) or "") + " ".join(
            c for line, c in comments.items() if first <= line <= func.end_lineno)
        if SOURCE_WORDS.search(text):
            continue
        found.extend((func.name, line, what) for line, what in sorted(set(hits)))
    return found


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--count", action="store_true", help="print the count only")
    parser.add_argument("paths", nargs="*", type=Path)
    args = parser.parse_args(argv)
    paths = args.paths or sorted((REPO / "tests").glob("*.py"))
    total = 0
    for path in paths:
        for name, line, what in audit(path):
            total += 1
            if not args.count:
                print(f"{path.relative_to(REPO)}:{line} {name}: {what}")
    print(f"{total} unsourced tolerance assertions in {len(paths)} files")
    return 1 if total else 0


if __name__ == "__main__":
    sys.exit(main())
