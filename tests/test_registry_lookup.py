"""Looking one name up imports only the module that registers it (``Registry.get``).

Each check runs in a fresh interpreter: this test process has loaded every registry
already, and a module imported once does not register its classes again.
"""

from __future__ import annotations

import json
import subprocess
import sys
import textwrap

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
        import warnings
        from clawlike import registry

        same = {{}}
        for attribute in {list(REGISTRIES)!r}:
            chosen = getattr(registry, attribute)
            names = registry.registering_modules(chosen.package)
            looked_up = {{name: chosen.get(name) for name in names}}  # before any whole load
            with warnings.catch_warnings():
                warnings.simplefilter("error")  # e.g. a built-in name registered twice
                loaded = dict(chosen.items())  # the whole load
            same[attribute] = {{name: cls is loaded[name] for name, cls in looked_up.items()}}
        print(json.dumps(same))
    """)
    same = json.loads(done.stdout)
    for attribute in REGISTRIES:
        assert same[attribute] and all(same[attribute].values()), (attribute, same[attribute])


def installed_plugin(tmp_path, module: str, entry_points: str) -> str:
    """A plugin distribution (its module and entry points) in ``tmp_path``; the path to
    put on ``sys.path``."""
    (tmp_path / "clawlike_test_plugin.py").write_text(textwrap.dedent(module))
    info = tmp_path / "clawlike_test_plugin-0.1.dist-info"
    info.mkdir()
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: clawlike-test-plugin\n"
                                   "Version: 0.1\n")
    (info / "entry_points.txt").write_text(textwrap.dedent(entry_points))
    return str(tmp_path)


SHADOW = """
    from clawlike.problems.simple import SmoothAdvection
    from clawlike.registry import register_problem

    class Shadow(SmoothAdvection):
        pass
"""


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


def test_a_plugin_named_like_a_builtin_is_still_reported_on_lookup(tmp_path):
    path = installed_plugin(tmp_path, SHADOW, """
        [clawlike.problems]
        dam-break = clawlike_test_plugin:Shadow
    """)
    qualname, messages = dam_break_looked_up(path=path)
    assert qualname == "DamBreak"
    assert any("plugin 'dam-break'" in m and "is not used" in m for m in messages), messages


def test_a_plugin_module_registering_a_builtins_name_wins_as_in_the_whole_load(tmp_path):
    """The module of a plugin (named otherwise) registers ``dam-break`` when imported:
    as the whole load does, the lookup imports it, and its class replaces the built-in."""
    path = installed_plugin(tmp_path, SHADOW + """
    register_problem("dam-break")(Shadow)
    """, """
        [clawlike.problems]
        shadow-flow = clawlike_test_plugin:Shadow
    """)
    qualname, messages = dam_break_looked_up(path=path)
    assert qualname == "Shadow"
    assert any("registered twice" in m for m in messages), messages


def test_a_broken_plugin_is_reported_on_lookup(tmp_path):
    path = installed_plugin(tmp_path, "raise ImportError('this plugin is broken')\n", """
        [clawlike.problems]
        broken-flow = clawlike_test_plugin:Nothing
    """)
    qualname, messages = dam_break_looked_up(path=path)
    assert qualname == "DamBreak"
    assert any("could not load problem plugin 'broken-flow'" in m for m in messages), messages


def test_a_users_class_under_a_builtin_name_is_looked_up_and_reported():
    qualname, messages = dam_break_looked_up("""
        from clawlike.problems.simple import SmoothAdvection

        class Mine(SmoothAdvection):  # registered before the built-in's module is imported
            pass

        register_problem("dam-break")(Mine)
    """)
    assert qualname == "Mine"
    assert any("the built-in" in m and "is not used" in m for m in messages), messages


def test_a_name_registered_in_two_modules_is_left_to_the_whole_load(tmp_path, monkeypatch):
    package = tmp_path / "clawlike_scan_package"
    (package / "sub").mkdir(parents=True)
    (package / "__init__.py").write_text("")
    (package / "sub" / "__init__.py").write_text('register_source("from-init")\n')
    (package / "one.py").write_text('@register_problem("twice")\nclass A: ...\n'
                                    '@register_problem( \'single\' )\nclass B: ...\n')
    (package / "sub" / "two.py").write_text('register_problem("twice")(object)\n'
                                            'register_riemann("called")(object)\n')
    monkeypatch.syspath_prepend(str(tmp_path))
    assert registering_modules("clawlike_scan_package") == {
        "single": "clawlike_scan_package.one",
        "from-init": "clawlike_scan_package.sub",
        "called": "clawlike_scan_package.sub.two",
    }
