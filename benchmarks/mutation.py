"""Mutation check of the built-in numerical kernels: does the test suite notice a changed operator?

Mutants are generated systematically, not picked by hand: every file given (default: the
Riemann solvers ``riemann/**/*.py``, ``clawlike/wavestep.py`` and ``clawlike/limiters.py``) is
parsed with :mod:`ast`, and inside every kernel function (decorated with a Numba ``jit``;
``--all-functions`` takes every function) each of these nodes gives one mutant:

- arithmetic and bitwise operators, also augmented (``+ -``, ``* /``, ``// /``, ``% *``,
  ``** *``, ``| &``, ``^ &``): the operator swapped as listed;
- unary signs: ``-x`` → ``x``, ``+x`` → ``-x``, ``not x`` → ``x``, ``~x`` → ``x``;
- comparisons, each operator of a chain: negated (``<`` → ``>=``, ``<=`` → ``>``,
  ``==`` → ``!=``, ``is`` → ``is not``, ``in`` → ``not in`` and back);
- the boolean constants ``True`` ↔ ``False``.

The change is made in the source text at the node's position (the rest of the file, line
numbers included, stays as it is). Each mutant runs ``pytest -x -q`` on the chosen test subset
(``--tests``) in a temporary copy of the repository: the package is assembled there from
``[tool.setuptools]`` of pyproject.toml and put first on ``PYTHONPATH``, and each mutant gets
its own ``NUMBA_CACHE_DIR``, seeded from a cache of the unmutated package from which the
entries of the mutated module and of every module importing it (Numba inlines compiled
callees and does not invalidate their callers) are removed, so the mutant is recompiled.

Each mutant runs only the tests that exercise its file (:data:`TESTS_FOR`, the first pattern
that matches; :data:`DEFAULT_TESTS` for any other file, or ``--tests`` for all), quickest
killers first, with ``-x`` so that a killed mutant stops at its first failing test. The copy is
warmed once with the union of the subsets of the chosen mutants, so a mutant recompiles only
its own module and the modules that import it (a few seconds for a Riemann solver).

A mutant is *killed* when the tests fail, *killed (timeout)* when they run longer than
``--timeout-factor`` times the unmutated subset's time (plus a compile allowance): the
unmutated subset passes in that time, so a timeout means the mutant hangs or slows a run to
its step limit, and these are listed apart so that the reader can judge; *survived* when
the tests pass. ``--sample N --seed S`` runs a random sample of N mutants (report the
fraction run); ``--match REGEX`` only the mutants whose name matches; ``--jobs J`` runs J
copies at once. ``--json`` is rewritten after every mutant (so a long run can be polled) and
records the commit and whether the mutated files differed from it.

    python benchmarks/mutation.py --files clawlike/limiters.py --list
    python benchmarks/mutation.py --sample 60 --seed 1 --jobs 2 --json mutation.json
"""

from __future__ import annotations

import argparse
import ast
import fnmatch
import json
import os
import random
import re
import shlex
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import tomllib
from concurrent.futures import ThreadPoolExecutor
from dataclasses import asdict, dataclass
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
DEFAULT_FILES = ("riemann/**/*.py", "clawlike/wavestep.py", "clawlike/limiters.py")
#: Fast tests that exercise the kernels, quickest killers first (``pytest -x`` stops early).
DEFAULT_TESTS = (
    "tests/test_wavestep_kernels.py", "tests/test_limiters.py", "tests/test_riemann_contract.py",
    "tests/test_acoustics_solver.py", "tests/test_smooth_shallow_water.py",
    "tests/test_fast_paths.py", "tests/test_numerics.py",
)
_SW = "tests/test_riemann_contract.py tests/test_shallow_water_solvers.py " \
      "tests/test_near_vacuum.py tests/test_hard_cases.py tests/test_hard_cases_window.py " \
      "tests/test_hard_cases_bed.py tests/test_mutation_killers.py tests/test_numerics.py " \
      "tests/test_fast_paths.py tests/test_smooth_shallow_water.py tests/test_bad_input.py"
#: The tests run on a mutant of a file: (fnmatch pattern, pytest arguments), first match wins.
#: Chosen by which tests build the file's solver or call its kernels (grep of tests/).
TESTS_FOR = (
    ("clawlike/limiters.py", "tests/test_limiters.py tests/test_wavestep_kernels.py "
     "tests/test_numerics.py tests/test_smooth_shallow_water.py"),
    ("clawlike/wavestep.py", "tests/test_wavestep_kernels.py tests/test_mutation_killers.py "
     "tests/test_fast_paths.py tests/test_numerics.py tests/test_smooth_shallow_water.py "
     "tests/test_acoustics_solver.py tests/test_variable_coefficients.py "
     "tests/test_shallow_water_solvers.py tests/test_near_vacuum.py tests/test_euler.py"),
    ("clawlike/weno.py", "tests/test_mol.py tests/test_mutation_killers.py"),
    ("clawlike/mol.py", "tests/test_mol.py tests/test_mutation_killers.py"),
    ("clawlike/ssp.py", "tests/test_mol.py tests/test_mutation_killers.py"),
    ("clawlike/timeloop/window.py", "tests/test_hard_cases_window.py tests/test_compiled_step.py"),
    ("clawlike/timeloop/kernels.py", "tests/test_fast_paths.py tests/test_output.py"),
    ("sources/friction.py", "tests/test_granular_sources.py tests/test_granular_fast_paths.py "
     "tests/test_friction_integrators.py tests/test_compiled_step.py"),
    ("sources/friction_integrators.py", "tests/test_friction_integrators.py "
     "tests/test_mutation_killers.py tests/test_granular_sources.py tests/test_pouliquen.py"),
    ("sources/pouliquen_trbdf2.py", "tests/test_pouliquen_kernel.py "
     "tests/test_friction_integrators.py tests/test_pouliquen.py tests/test_compiled_step.py"),
    ("riemann/acoustics*.py", "tests/test_acoustics_solver.py tests/test_riemann_contract.py "
     "tests/test_variable_coefficients.py tests/test_mutation_killers.py tests/test_numerics.py"),
    ("riemann/euler*.py", "tests/test_euler.py tests/test_riemann_contract.py "
     "tests/test_mutation_killers.py"),
    ("riemann/burgers.py", "tests/test_riemann_contract.py tests/test_numerics.py "
     "tests/test_mutation_killers.py tests/test_bad_input.py"),
    ("riemann/advection.py", "tests/test_riemann_contract.py tests/test_numerics.py "
     "tests/test_mutation_killers.py"),
    ("riemann/compiled.py", "tests/test_mutation_killers.py tests/test_riemann_contract.py "
     "tests/test_fast_paths.py tests/test_numerics.py tests/test_bad_input.py"),
    ("riemann/shallow_water/*.py", _SW),
)
BINARY = {ast.Add: "-", ast.Sub: "+", ast.Mult: "/", ast.Div: "*", ast.FloorDiv: "/",
          ast.Mod: "*", ast.Pow: "*", ast.BitOr: "&", ast.BitAnd: "|", ast.BitXor: "&"}
SYMBOL = {ast.Add: "+", ast.Sub: "-", ast.Mult: "*", ast.Div: "/", ast.FloorDiv: "//",
          ast.Mod: "%", ast.Pow: "**", ast.BitOr: "|", ast.BitAnd: "&", ast.BitXor: "^"}
COMPARE = {ast.Lt: ("<", ">="), ast.LtE: ("<=", ">"), ast.Gt: (">", "<="),
           ast.GtE: (">=", "<"), ast.Eq: ("==", "!="), ast.NotEq: ("!=", "=="),
           ast.Is: ("is not|is", None), ast.IsNot: ("is not", "is"),
           ast.In: ("not in|in", None), ast.NotIn: ("not in", "in")}
UNARY = {ast.USub: ("-", ""), ast.UAdd: ("+", "-"), ast.Not: ("not", ""), ast.Invert: ("~", "")}


@dataclass(frozen=True)
class Mutant:
    """One change: bytes [start, end) of ``path`` replaced by ``new`` (``old`` was there)."""

    path: str
    line: int
    column: int  # 1-based, in bytes
    start: int
    end: int
    old: str
    new: str
    function: str

    @property
    def name(self) -> str:
        return (f"{self.path}:{self.line}:{self.column} {self.function}: "
                f"{self.old.strip()!r} -> {self.new!r}")


# -- generating mutants ------------------------------------------------------------------------
def _offsets(source: bytes) -> list[int]:
    """Byte offset of the start of every line (ast positions are UTF-8 byte columns)."""
    starts, pos = [0], 0
    for line in source.splitlines(keepends=True):
        pos += len(line)
        starts.append(pos)
    return starts


def _is_kernel(node: ast.FunctionDef) -> bool:
    return any("jit" in ast.unparse(d) for d in node.decorator_list)


def _find(source: bytes, lo: int, hi: int, pattern: str) -> tuple[int, int] | None:
    """Span of the operator ``pattern`` in source[lo:hi] outside comments (between operands)."""
    text = source[lo:hi].decode()
    text = re.sub(r"#[^\n]*", lambda m: " " * len(m.group().encode()), text)
    symbols = r"[-+*/%<>=!&|^~]"
    if pattern[0].isalpha():
        regex = rf"(?<![\w])(?:{pattern})(?![\w])"
    else:
        regex = rf"(?<!{symbols}){re.escape(pattern)}(?!{symbols})"
    match = re.search(regex, text)
    if match is None:
        return None
    prefix = len(text[: match.start()].encode())
    return lo + prefix, lo + prefix + len(match.group().encode())


def _node_mutants(node, source, pos, emit) -> None:
    """Emit the mutants of one AST node (see the module docstring for the operators)."""
    if isinstance(node, ast.BinOp | ast.AugAssign) and type(node.op) in BINARY:
        left = node.left if isinstance(node, ast.BinOp) else node.target
        right = node.right if isinstance(node, ast.BinOp) else node.value
        suffix = "" if isinstance(node, ast.BinOp) else "="
        span = _find(source, pos(left, end=True), pos(right), SYMBOL[type(node.op)] + suffix)
        emit(node, span, BINARY[type(node.op)] + suffix)
    elif isinstance(node, ast.UnaryOp) and type(node.op) in UNARY:
        symbol, new = UNARY[type(node.op)]
        emit(node, _find(source, pos(node), pos(node.operand), symbol), new)
    elif isinstance(node, ast.Compare):
        operands = [node.left, *node.comparators]
        for k, op in enumerate(node.ops):
            pattern, new = COMPARE[type(op)]
            span = _find(source, pos(operands[k], end=True), pos(operands[k + 1]), pattern)
            if new is None:  # "is" / "in": the match tells which form it was
                new = "is not" if pattern.startswith("is") else "not in"
            emit(node, span, new)
    elif isinstance(node, ast.Constant) and isinstance(node.value, bool):
        emit(node, (pos(node), pos(node, end=True)), str(not node.value))


def mutants_of(path: Path, all_functions: bool = False) -> list[Mutant]:
    """Every mutant of the kernel functions of one file, in source order."""
    source = path.read_bytes()
    starts = _offsets(source)
    rel = str(path.relative_to(REPO))
    found: list[Mutant] = []

    def pos(node, end=False):
        if end:
            return starts[node.end_lineno - 1] + node.end_col_offset
        return starts[node.lineno - 1] + node.col_offset

    for func in ast.walk(ast.parse(source)):
        if not isinstance(func, ast.FunctionDef) or not (all_functions or _is_kernel(func)):
            continue

        def emit(node, span, new, func=func):
            if span is None:
                raise RuntimeError(f"{rel}:{node.lineno}: operator not found in the source")
            old = source[span[0]:span[1]].decode()
            line = source[: span[0]].count(b"\n") + 1
            column = span[0] - starts[line - 1] + 1
            found.append(Mutant(rel, line, column, span[0], span[1], old, new, func.name))

        for node in (n for statement in func.body for n in ast.walk(statement)):
            _node_mutants(node, source, pos, emit)  # decorators and defaults left alone
    unique = {(m.start, m.end, m.new): m for m in found}  # nested kernels are walked twice
    return sorted(unique.values(), key=lambda m: (m.path, m.start))


def collect(patterns, all_functions=False) -> list[Mutant]:
    """Mutants of the files matching ``patterns``, in the order of the patterns (so a run can
    take first the files it wants first), each file once."""
    files = list(dict.fromkeys(p for pattern in patterns
                               for p in sorted(REPO.glob(pattern)) if p.is_file()))
    return [m for f in files for m in mutants_of(f, all_functions)]


# -- the copy of the repository ----------------------------------------------------------------
def package_dirs() -> list[tuple[str, str]]:
    """(import path as a directory, source directory) pairs, outermost packages first."""
    config = tomllib.loads((REPO / "pyproject.toml").read_text())
    mapping = config.get("tool", {}).get("setuptools", {}).get("package-dir", {})
    if not mapping:
        names = config.get("tool", {}).get("setuptools", {}).get("packages", ["clawlike"])
        mapping = {name: name.replace(".", "/") for name in names if "." not in name}
    return sorted(((pkg.replace(".", "/"), src) for pkg, src in mapping.items()),
                  key=lambda item: item[0].count("/"))


def installed_path(rel: str) -> str:
    """Where repository file ``rel`` lands in the assembled package (``pkg/...``)."""
    best = max((item for item in package_dirs() if rel.startswith(item[1].rstrip("/") + "/")),
               key=lambda item: len(item[1]))
    return best[0] + rel[len(best[1].rstrip("/")):]


def make_copy(root: Path) -> None:
    """Tracked files of the repository under ``root/repo`` (package sources left out, so they
    cannot shadow it) and the assembled package under ``root/pkg``."""
    sources = {src.rstrip("/") for _, src in package_dirs()}
    tracked = subprocess.run(["git", "ls-files"], cwd=REPO, capture_output=True, text=True,
                             check=True).stdout.split()
    for rel in tracked:
        target = root / "repo" / rel
        if rel.split("/")[0] in sources or not (REPO / rel).is_file():
            continue
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(REPO / rel, target)
    for pkg, src in package_dirs():
        shutil.copytree(REPO / src, root / "pkg" / pkg, dirs_exist_ok=True,
                        ignore=shutil.ignore_patterns("__pycache__"))


def dependents(pkg_root: Path, module_file: str) -> set[str]:
    """Stems of package modules that import, directly or not, the module at ``module_file``."""
    def module_name(path: Path) -> str:
        return ".".join(path.relative_to(pkg_root).with_suffix("").parts)

    imports: dict[str, set[str]] = {}
    for path in pkg_root.rglob("*.py"):
        names = set()
        for node in ast.walk(ast.parse(path.read_bytes())):
            if isinstance(node, ast.ImportFrom) and node.module:
                names.add(node.module)
            elif isinstance(node, ast.Import):
                names.update(alias.name for alias in node.names)
        imports[module_name(path)] = names
    wanted = {module_name(pkg_root / module_file)}

    def uses(names):
        return any(n in wanted or n.startswith(tuple(w + "." for w in wanted)) for n in names)

    while True:
        more = {m for m, names in imports.items() if m not in wanted and uses(names)}
        if not more:
            return {name.rsplit(".", 1)[-1] for name in wanted}
        wanted |= more


def seeded_cache(pristine: Path, target: Path, stems: set[str]) -> None:
    """Copy the unmutated cache without the entries of the modules in ``stems``."""
    def ignore(_, names):
        return [n for n in names if n.split(".", 1)[0] in stems]

    shutil.copytree(pristine, target, ignore=ignore)


# -- running ------------------------------------------------------------------------------------
@dataclass
class Outcome:
    mutant: str
    status: str  # "killed", "killed (timeout)", "survived"
    seconds: float
    detail: str = ""


def tests_for(path: str, override: str | None = None) -> tuple[str, ...]:
    """The pytest arguments run on a mutant of repository file ``path``."""
    if override:
        return tuple(shlex.split(override))
    chosen = next((tests for pattern, tests in TESTS_FOR if fnmatch.fnmatch(path, pattern)),
                  " ".join(DEFAULT_TESTS))
    return tuple(a for a in shlex.split(chosen)
                 if not a.startswith("tests/") or (REPO / a.split("::")[0]).exists())


#: Imported once by the server of a slot (not clawlike): each mutant's pytest is a fork of it.
PRELOAD = ("numpy", "scipy", "scipy.optimize", "scipy.integrate", "numba", "xarray", "netCDF4",
           "matplotlib", "hypothesis", "pytest", "_pytest.python", "tqdm")
#: Keywords of the test ids that exercise a file, run first (``pytest -x`` stops there).
FIRST = (("*/augmented.py", "augmented"), ("*/fwave.py", "fwave"), ("*/hlle.py", "hlle"),
         ("*/roe.py", "roe"), ("*/hydrostatic_hll.py", "hydrostatic"),
         ("*/acoustics_variable.py", "variable"), ("*/acoustics.py", "acoustics"),
         ("*/burgers.py", "burgers"), ("*/advection.py", "advection"), ("*/euler*.py", "euler"),
         ("*/friction_integrators.py", "friction"),
         ("*/pouliquen_trbdf2.py", "pouliquen"), ("*/after_step.py", "after_step"))


def first_keywords(path: str) -> str:
    return ",".join(k for pattern, k in FIRST if fnmatch.fnmatch(path, pattern))


def pytest_collection_modifyitems(session, config, items):
    """Plugin hook (``-p mutation``): tests whose id names the mutated file's solver first."""
    keys = [k for k in os.environ.get("MUTATION_FIRST", "").split(",") if k]
    if keys:
        items.sort(key=lambda item: not any(k in item.nodeid.lower() for k in keys))


def serve() -> int:
    """A slot's server: preload the libraries, then fork one pytest per request line.

    Request (JSON on stdin): {"env": {...}, "args": [...], "out": path}; answer (stdout):
    {"pid": child} at once, then {"status": exit code} when it ends. A fork saves each
    mutant the import of NumPy, SciPy, Numba, xarray, ... (about 1.3 s of CPU).
    """
    import importlib

    for name in PRELOAD:
        importlib.import_module(name)
    import numba.core.config

    for line in sys.stdin:
        request = json.loads(line)
        pid = os.fork()
        if pid == 0:
            os.setsid()
            os.environ.update(request["env"])
            numba.core.config.CACHE_DIR = request["env"]["NUMBA_CACHE_DIR"]
            sys.path[:0] = request["env"]["PYTHONPATH"].split(os.pathsep)
            os.dup2(os.open(os.devnull, os.O_RDONLY), 0)  # the requests are not its input
            fd = os.open(request["out"], os.O_WRONLY | os.O_CREAT | os.O_TRUNC)
            os.dup2(fd, 1)
            os.dup2(fd, 2)
            import pytest

            try:
                code = pytest.main(request["args"])
            except BaseException:  # noqa: B036 - any failure of the child is a failed run
                code = 99
            sys.stdout.flush()
            sys.stderr.flush()
            os._exit(int(code))
        print(json.dumps({"pid": pid}), flush=True)
        _, status = os.waitpid(pid, 0)
        print(json.dumps({"status": os.waitstatus_to_exitcode(status)}), flush=True)
    return 0


class Slot:
    """One copy of the repository, warmed once, in which mutants run one after another."""

    def __init__(self, root: Path, test_sets: list[tuple[str, ...]]):
        self.root = root
        make_copy(root)
        self.server = subprocess.Popen(
            [sys.executable, str(root / "repo" / "benchmarks" / "mutation.py"), "--serve"],
            cwd=root / "repo", stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
        self.pristine = root / "cache-pristine"
        union = list(dict.fromkeys(a for tests in test_sets for a in tests))
        ok, _, out = self._pytest(self.pristine, union)  # compiles everything once
        if not ok:
            raise RuntimeError(f"the unmutated tests fail in {root}:\n{out[-3000:]}")
        self.baseline: dict[tuple[str, ...], float] = {}

    def time_of(self, tests: tuple[str, ...]) -> float:
        """The unmutated subset's time with a warm cache (measured on first use)."""
        if tests not in self.baseline:
            ok, self.baseline[tests], out = self._pytest(self.pristine, list(tests))
            if not ok:
                raise RuntimeError(f"the unmutated subset fails in {self.root}:\n{out[-3000:]}")
        return self.baseline[tests]

    def _pytest(self, cache: Path, tests, timeout: float | None = None, first: str = ""):
        path = os.pathsep.join([str(self.root / "pkg"), str(self.root / "repo" / "benchmarks"),
                                os.environ.get("PYTHONPATH", "")]).rstrip(os.pathsep)
        env = {"NUMBA_CACHE_DIR": str(cache), "CLAWLIKE_QUIET_COMPILE": "1",
               "PYTHONPATH": path, "MUTATION_FIRST": first}
        # CI runs the default suite and the ``slow`` tests, so both may kill a mutant;
        # ``expensive`` tests (run by hand only) may not.
        args = ["-x", "-q", "-p", "no:cacheprovider", "-p", "no:randomly", "-p", "mutation",
                "-o", "addopts=", "-m", "not expensive", *tests]
        out_file = self.root / "pytest.out"
        start = time.perf_counter()
        self.server.stdin.write(json.dumps({"env": env, "args": args,
                                            "out": str(out_file)}) + "\n")
        self.server.stdin.flush()
        pid = json.loads(self.server.stdout.readline())["pid"]
        timer = None
        if timeout is not None:
            import threading

            timer = threading.Timer(timeout, lambda: _kill_group(pid))
            timer.start()
        status = json.loads(self.server.stdout.readline())["status"]
        seconds = time.perf_counter() - start
        if timer is not None:
            timer.cancel()
        _kill_group(pid)  # what the tests started and left behind
        out = out_file.read_text(errors="replace")
        if timeout is not None and seconds >= timeout and status < 0:
            return None, seconds, out
        return status == 0, seconds, out

    def close(self):
        self.server.stdin.close()
        self.server.wait()

    def run(self, mutant: Mutant, tests: tuple[str, ...], timeout: float) -> Outcome:
        target = self.root / "pkg" / installed_path(mutant.path)
        original = target.read_bytes()
        stat = target.stat()
        cache = Path(tempfile.mkdtemp(dir=self.root, prefix="cache-"))
        shutil.rmtree(cache)
        stale = dependents(self.root / "pkg", installed_path(mutant.path))
        seeded_cache(self.pristine, cache, stale)
        try:
            target.write_bytes(original[: mutant.start] + mutant.new.encode()
                               + original[mutant.end:])
            ok, seconds, out = self._pytest(cache, list(tests), timeout,
                                            first_keywords(mutant.path))
        finally:
            target.write_bytes(original)
            os.utime(target, ns=(stat.st_atime_ns, stat.st_mtime_ns))
            shutil.rmtree(cache, ignore_errors=True)
        if ok is None:
            return Outcome(mutant.name, "killed (timeout)", seconds, f"> {timeout:.0f} s")
        failed = [line for line in out.splitlines() if line.startswith(("FAILED", "ERROR"))]
        return Outcome(mutant.name, "survived" if ok else "killed", seconds,
                       failed[0] if failed else "")


def _kill_group(pid: int) -> None:
    try:
        os.killpg(pid, signal.SIGKILL)
    except (ProcessLookupError, PermissionError):
        pass


def run_all(mutants, tests_of, jobs, timeout_factor, allowance, log, progress=None):
    """Run every mutant; ``tests_of(mutant)`` gives its pytest arguments."""
    base = Path(tempfile.mkdtemp(prefix="clawlike-mutation-"))
    test_sets = list(dict.fromkeys(tests_of(m) for m in mutants))
    slots: list[Slot] = []
    try:
        with ThreadPoolExecutor(jobs) as pool:
            slots = list(pool.map(lambda k: Slot(base / f"slot{k}", test_sets), range(jobs)))
        queue = list(enumerate(mutants))
        outcomes: list[Outcome | None] = [None] * len(mutants)
        baseline: dict[tuple[str, ...], float] = {}

        def worker(slot):
            while queue:
                k, mutant = queue.pop(0)
                tests = tests_of(mutant)
                if tests not in baseline:
                    baseline[tests] = slot.time_of(tests)
                    log(f"unmutated subset {baseline[tests]:.1f} s (timeout "
                        f"{timeout_factor * baseline[tests] + allowance:.0f} s): "
                        f"{' '.join(tests)}")
                outcomes[k] = slot.run(mutant, tests,
                                       timeout_factor * baseline[tests] + allowance)
                log(f"[{sum(o is not None for o in outcomes)}/{len(mutants)}] "
                    f"{outcomes[k].status:16s} {outcomes[k].seconds:5.0f} s  {mutant.name}")
                if progress is not None:
                    progress([o for o in outcomes if o is not None], baseline)

        with ThreadPoolExecutor(jobs) as pool:
            list(pool.map(worker, slots))
        return outcomes, baseline
    finally:
        for slot in slots:
            slot.close()
        shutil.rmtree(base, ignore_errors=True)


def summary(outcomes, total, baseline) -> dict:
    counts = {s: sum(o.status == s for o in outcomes)
              for s in ("killed", "killed (timeout)", "survived")}
    run = len(outcomes)
    killed = counts["killed"] + counts["killed (timeout)"]
    per_file: dict[str, dict[str, int]] = {}
    for o in outcomes:
        row = per_file.setdefault(o.mutant.split(":", 1)[0],
                                  {"run": 0, "killed": 0, "killed (timeout)": 0, "survived": 0})
        row["run"] += 1
        row[o.status] += 1
    return {"mutants_generated": total, "mutants_run": run, "fraction_run": run / total,
            **counts, "fraction_killed": killed / run if run else float("nan"),
            "per_file": per_file,
            "unmutated_subsets_s": {" ".join(t): s for t, s in baseline.items()},
            "survivors": [o.mutant for o in outcomes if o.status == "survived"],
            "timeouts": [o.mutant for o in outcomes if o.status == "killed (timeout)"]}


def commit_of(paths) -> dict:
    """HEAD of the repository and which of ``paths`` differ from it (uncommitted edits)."""
    def git(*args):
        return subprocess.run(["git", *args], cwd=REPO, capture_output=True, text=True).stdout

    dirty = git("status", "--porcelain", "--", *sorted(set(paths))).split("\n")
    return {"commit": git("rev-parse", "--short", "HEAD").strip(),
            "uncommitted": [line[3:] for line in dirty if line.strip()]}


def without_column(name: str) -> str:
    return re.sub(r"^(\S+?:\d+):\d+ ", r"\1 ", name)


def survivors_in(path: Path) -> set[str]:
    """Names of the surviving mutants in a --json output or in a log of this script."""
    text = path.read_text()
    if text.lstrip().startswith("{"):
        return set(json.loads(text)["summary"]["survivors"])
    marker = "survived"
    return {line.split(" s  ", 1)[1].strip() for line in text.splitlines()
            if line.startswith("[") and f"] {marker}" in line and " s  " in line}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--files", nargs="+", default=list(DEFAULT_FILES),
                        help="glob patterns relative to the repository")
    parser.add_argument("--tests", default=None,
                        help="pytest arguments (one string) run on every mutant, instead of "
                             "the per-file subsets of TESTS_FOR")
    parser.add_argument("--deselect", nargs="*", default=[],
                        help="test ids left out of every subset (e.g. a test failing on the "
                             "unmutated code, which would stop every run)")
    parser.add_argument("--all-functions", action="store_true",
                        help="mutate every function, not only the Numba kernels")
    parser.add_argument("--sample", type=int, default=0, help="run N random mutants (0: all)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--match", help="run only the mutants whose name matches this regex")
    parser.add_argument("--jobs", type=int, default=1)
    parser.add_argument("--timeout-factor", type=float, default=4.0)
    parser.add_argument("--compile-allowance", type=float, default=60.0,
                        help="seconds added to the timeout for recompiling the mutated module")
    parser.add_argument("--list", action="store_true", help="only list the mutants")
    parser.add_argument("--only-from", type=Path,
                        help="run only the survivors of an earlier run (its --json output "
                             "or its log), e.g. after adding tests")
    parser.add_argument("--json", type=Path, help="write the outcomes here (after each mutant)")
    parser.add_argument("--serve", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.serve:
        return serve()
    mutants = collect(args.files, args.all_functions)
    if args.list:
        for m in mutants:
            print(m.name)
        print(f"{len(mutants)} mutants")
        return 0
    chosen = mutants
    if args.only_from:  # names without a column (older logs) match every column
        names = {without_column(name) for name in survivors_in(args.only_from)}
        chosen = [m for m in chosen if without_column(m.name) in names]
    if args.match:
        chosen = [m for m in chosen if re.search(args.match, m.name)]
    if args.sample and args.sample < len(chosen):
        chosen = sorted(random.Random(args.seed).sample(chosen, args.sample),
                        key=lambda m: (m.path, m.start))
    source = commit_of(m.path for m in chosen)

    def tests_of(mutant):
        return tests_for(mutant.path, args.tests) + tuple(
            f"--deselect={test}" for test in args.deselect)

    def write(outcomes, baseline):
        if args.json:
            args.json.write_text(json.dumps(
                {"summary": summary(outcomes, len(mutants), baseline), **source,
                 "files": args.files, "seed": args.seed, "chosen": len(chosen),
                 "deselected": args.deselect,
                 "outcomes": [asdict(o) for o in outcomes]}, indent=1))

    outcomes, baseline = run_all(chosen, tests_of, args.jobs, args.timeout_factor,
                                 args.compile_allowance, lambda text: print(text, flush=True),
                                 write)
    write(outcomes, baseline)
    print(json.dumps(summary(outcomes, len(mutants), baseline), indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
