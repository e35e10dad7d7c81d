"""The README's Python examples run as written; its test command is the one CI runs."""

from __future__ import annotations

import re
import sys
import types
from pathlib import Path

README = Path(__file__).resolve().parents[1] / "README.md"


def python_blocks() -> list[str]:
    return re.findall(r"```python\n(.*?)```", README.read_text(), flags=re.S)


def test_readme_python_examples_execute(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # the examples write files
    blocks = python_blocks()
    assert len(blocks) >= 2
    for number, block in enumerate(blocks):
        module = types.ModuleType(f"readme_example_{number}")
        sys.modules[module.__name__] = module  # dataclasses look their module up
        try:
            exec(compile(block, str(README), "exec"), module.__dict__)
        finally:
            del sys.modules[module.__name__]


def test_ci_runs_the_readme_test_command():
    ci = (README.parent / ".ci" / "run").read_text()
    command = re.search(r"TEST_COMMAND='(.*)'", ci).group(1)
    assert command in README.read_text().splitlines()
