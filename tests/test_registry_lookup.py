"""Looking one name up imports only the module that registers it (``Registry.get``).

Each check runs in a fresh interpreter: this test process has loaded every registry
already, and a module imported once does not register its classes again.
"""

from __future__ import annotations

import json
import subprocess
import sys
import textwrap

import pytest

from clawlike.registry import problems, registering_modules, riemann_solvers, sources

REGISTRIES = {"problems": problems, "riemann_solvers": riemann_solvers, "sources": sources}


def run_fresh(code: str, path: str | None = None) -> subprocess.CompletedProcess:
    prefix = f"import sys; sys.path.insert(0, {path!r})\n" if path else ""
    done = subprocess.run([sys.executable, "-c", prefix + textwrap.dedent(code)],
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    return done


def test_looking_up_the_dam_break_imports_no_other_problem_module():
    done = run_fresh("""
        import sys
        from clawlike.registry import problems
        cls = problems.get("dam-break")
        loaded = sorted(m for m in sys.modules if m.startswith("clawlike.problems."))
        print(cls.__module__, cls.__qualname__, *loaded)
    """)
    module, qualname, *loaded = done.stdout.split()
    assert (module, qualname) == ("clawlike.problems.shallow_water", "DamBreak")
    assert loaded == ["clawlike.problems.shallow_water"]


def test_every_builtin_is_found_in_its_source_and_looked_up_as_the_whole_load_has_it():
    """Each built-in name, looked up before any whole load, is the very class that the
    whole load registers (``items()`` afterwards, in the same process)."""
    for registry in REGISTRIES.values():
        builtin = sorted(name for name, cls in registry.items() if registry._is_builtin(cls))
        assert sorted(registering_modules(registry.package)) == builtin, (
            f"a built-in {registry.kind} not registered by a literal "
            "@register_...(\"name\") is looked up by loading every module")
    done = run_fresh(f"""
        import json
        from clawlike import registry

        same = {{}}
        for attribute in {list(REGISTRIES)!r}:
            chosen = getattr(registry, attribute)
            names = registry.registering_modules(chosen.package)
            looked_up = {{name: chosen.get(name) for name in names}}  # before any whole load
            loaded = dict(chosen.items())  # the whole load
            same[attribute] = {{name: cls is loaded[name] for name, cls in looked_up.items()}}
        print(json.dumps(same))
    """)
    same = json.loads(done.stdout)
    for attribute in REGISTRIES:
        assert same[attribute] and all(same[attribute].values()), (attribute, same[attribute])


@pytest.fixture
def plugin_named_dam_break(tmp_path):
    """A plugin whose entry point claims the built-in name ``dam-break``."""
    (tmp_path / "clawlike_shadow_plugin.py").write_text(textwrap.dedent("""
        from clawlike.problems.shallow_water import DamBreak

        class Shadow(DamBreak):
            pass
    """))
    info = tmp_path / "clawlike_shadow_plugin-0.1.dist-info"
    info.mkdir()
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: clawlike-shadow-plugin\n"
                                   "Version: 0.1\n")
    (info / "entry_points.txt").write_text(
        "[clawlike.problems]\ndam-break = clawlike_shadow_plugin:Shadow\n")
    return str(tmp_path)


def dam_break_looked_up(setup: str = "", path: str | None = None) -> tuple[str, list[str]]:
    """In a fresh interpreter, after ``setup``: the class ``problems.get("dam-break")``
    returns (its qualified name) and the warnings issued by ``setup`` and the lookup."""
    done = run_fresh(f"""
        import warnings
        from clawlike.registry import problems, register_problem
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
{textwrap.indent(textwrap.dedent(setup), " " * 12)}
            cls = problems.get("dam-break")
        print(cls.__qualname__)
        print(*[str(w.message) for w in caught], sep="\\n")
    """, path=path)
    qualname, *messages = done.stdout.splitlines()
    return qualname, messages


def test_a_plugin_named_like_a_builtin_is_still_reported_on_lookup(plugin_named_dam_break):
    qualname, messages = dam_break_looked_up(path=plugin_named_dam_break)
    assert qualname == "DamBreak"
    assert any("plugin 'dam-break'" in m and "is not used" in m for m in messages), messages


def test_a_users_class_under_a_builtin_name_is_looked_up_and_reported():
    qualname, messages = dam_break_looked_up("""
        from clawlike.problems.simple import SmoothAdvection

        class Mine(SmoothAdvection):  # registered before the built-in's module is imported
            pass

        register_problem("dam-break")(Mine)
    """)
    assert qualname == "Mine"
    assert any("the built-in" in m and "is not used" in m for m in messages), messages
