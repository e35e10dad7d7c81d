"""Name registries for problems, Riemann solvers and source terms.

Built-in entries register themselves with a decorator in a module of the
packages ``clawlike.problems``, ``clawlike.riemann`` and ``clawlike.sources``:
the registry imports every module of its package on first use, so a new
built-in is one new module and nothing else (no list of names). Looking one
name up (:meth:`Registry.get`) imports less when no plugin of its group is
installed: only the module whose source registers that name, found by reading
the package's files (about 1 ms; the whole load took 55 ms of ``clawlike run
dam-break``), unless a class of the user's holds the name. Third-party
packages add entries through the entry-point groups ``clawlike.problems``,
``clawlike.riemann`` and ``clawlike.sources``. An entry point's object is the
registered class itself (``"name = package.module:Class"``); a plugin that fails
to import produces a warning, never a crash.

Examples
--------
>>> from clawlike.registry import riemann_solvers
>>> "roe" in riemann_solvers.names()
True
"""

from __future__ import annotations

import pkgutil
import re
import warnings
from collections.abc import Callable
from importlib import import_module
from pathlib import Path
from typing import Any, TypeVar

from clawlike.errors import ClawlikeInputError, suggest

__all__ = [
    "Registry",
    "builtin_modules",
    "registering_modules",
    "problems",
    "riemann_solvers",
    "sources",
    "register_problem",
    "register_riemann",
    "register_source",
]

T = TypeVar("T")


class Registry:
    """A mapping from names to classes, merged from built-ins and entry points.

    Parameters
    ----------
    kind : str
        Human-readable kind (``"problem"``), used in error messages.
    group : str
        Entry-point group searched for plugins.
    package : str
        Package whose modules (and subpackages' modules) are imported, once and
        lazily, so that their decorators register the built-in entries.
    """

    def __init__(self, kind: str, group: str, package: str):
        self.kind = kind
        self.group = group
        self.package = package
        self._entries: dict[str, type] = {}
        self._loaded = False
        self._plugin_names: frozenset[str] | None = None

    def register(self, name: str) -> Callable[[type[T]], type[T]]:
        """Class decorator registering ``cls`` under ``name`` (sets ``cls.name``).

        A name registered twice warns. The later registration replaces the earlier
        one, except that a built-in (a class of this registry's package) never
        replaces a class registered by the user: a user's class registered under a
        built-in's name stays, even if the built-in module is imported afterwards.
        """

        def decorator(cls: type[T]) -> type[T]:
            cls.name = name  # type: ignore[attr-defined]
            self._add(name, cls)
            return cls

        return decorator

    def _is_builtin(self, cls: type) -> bool:
        module = getattr(cls, "__module__", "")
        return module == self.package or module.startswith(self.package + ".")

    def _add(self, name: str, cls: type) -> None:
        existing = self._entries.get(name)
        if existing is None or existing is cls or _same_class(existing, cls):
            self._entries[name] = cls
            return
        if self._is_builtin(cls) and not self._is_builtin(existing):
            warnings.warn(f"clawlike: {self.kind} {name!r} is registered by "
                          f"{_qualified(existing)}; the built-in {_qualified(cls)} is not "
                          "used", RuntimeWarning, stacklevel=4)
            return
        warnings.warn(f"clawlike: {self.kind} {name!r} registered twice: {_qualified(cls)} "
                      f"replaces {_qualified(existing)}", RuntimeWarning, stacklevel=4)
        self._entries[name] = cls

    def _load(self) -> None:
        if self._loaded:
            return
        self._loaded = True
        from importlib.metadata import entry_points  # imported here: not for --help

        for module in builtin_modules(self.package):
            import_module(module)
        for ep in entry_points(group=self.group):
            try:
                obj = ep.load()
            except Exception as exc:  # a broken plugin must not break clawlike
                warnings.warn(
                    f"clawlike: could not load {self.kind} plugin {ep.name!r} "
                    f"({ep.value}): {exc}",
                    RuntimeWarning,
                    stacklevel=3,
                )
                continue
            if self._entries.get(ep.name, obj) is not obj:
                warnings.warn(f"clawlike: {self.kind} plugin {ep.name!r} ({ep.value}) is not "
                              f"used: the name is taken by {_qualified(self._entries[ep.name])}",
                              RuntimeWarning, stacklevel=3)
                continue
            obj.name = ep.name
            self._entries[ep.name] = obj

    def unregister(self, name: str) -> type:
        """Remove ``name`` and return its class (for example a plugin withdrawn in a test)."""
        self._load()
        return self._entries.pop(name)

    def reload(self) -> None:
        """Forget cached entry points and scan them again (built-ins stay)."""
        self._loaded = False
        self._plugin_names = None
        self._load()

    def _plugins(self) -> frozenset[str]:
        """Names of this group's entry points (not loaded), scanned once."""
        if self._plugin_names is None:
            from importlib.metadata import entry_points

            self._plugin_names = frozenset(ep.name for ep in entry_points(group=self.group))
        return self._plugin_names

    def _builtin(self, name: str) -> type | None:
        """The built-in registered as ``name``, importing only the module that registers
        it, before the registry is loaded; None leaves it to the whole load.

        None when the group has any plugin (a plugin's module may register any name
        when it is imported, and one that fails to import is reported by the load),
        when no module's source registers ``name`` literally, when a class not of this
        package holds the name (the load warns about that conflict), or when the module
        did not register it.
        """
        if self._loaded or self._plugins():
            return None
        cls = self._entries.get(name)
        if cls is None:
            module = registering_modules(self.package).get(name)
            if module is None:
                return None
            import_module(module)
            cls = self._entries.get(name)
        return cls if cls is not None and self._is_builtin(cls) else None

    def names(self) -> list[str]:
        """Sorted list of registered names."""
        self._load()
        return sorted(self._entries)

    def items(self) -> list[tuple[str, type]]:
        """Sorted ``(name, class)`` pairs."""
        self._load()
        return sorted(self._entries.items())

    def get(self, key: str | type) -> type:
        """Look an entry up by name or return a class unchanged.

        Raises
        ------
        ClawlikeInputError
            For an unknown name; the message lists the known names and
            suggests the closest one.
        """
        if isinstance(key, type):
            return key
        if self.kind == "problem" and isinstance(key, str) and key.split(":")[0].endswith(".py"):
            from clawlike.problem_file import load_problem_file  # path/to/scene.py:Class

            return load_problem_file(key)
        builtin = self._builtin(key)
        if builtin is not None:
            return builtin
        self._load()
        try:
            return self._entries[key]
        except KeyError:
            known = ", ".join(self.names())
            raise ClawlikeInputError(
                f"unknown {self.kind} {key!r}{suggest(key, self._entries)}; known: {known}"
            ) from None

    def __contains__(self, key: Any) -> bool:
        self._load()
        return key in self._entries


def _qualified(cls: type) -> str:
    return f"{getattr(cls, '__module__', '?')}.{getattr(cls, '__qualname__', repr(cls))}"


def _same_class(a: type, b: type) -> bool:
    """The same class defined again (a module imported anew), not a different one."""
    return _qualified(a) == _qualified(b)


def builtin_modules(package: str) -> list[str]:
    """Every module of ``package`` and of its subpackages, sorted (private ones too)."""
    root = import_module(package)
    found = pkgutil.walk_packages(root.__path__, prefix=f"{package}.")
    return sorted(info.name for info in found)


#: A literal registration in a module's source, as a decorator or a call:
#: ``@register_problem("dam-break")``, ``register_problem("dam-break")(DamBreak)``.
_REGISTRATION = re.compile(r"""register_\w+\(\s*(["'])([^"'\\]+)\1\s*\)""")


def registering_modules(package: str) -> dict[str, str]:
    """Which module registers each name, read from the package's source files.

    Parameters
    ----------
    package : str
        A registry's package (``"clawlike.problems"``); its subpackages' modules
        are read too. The modules are not imported (the package itself is).

    Returns
    -------
    dict
        Name -> module, for each name registered with a literal string in exactly
        one module (a decorator or a call). A name found in two modules is left
        out: the whole load decides, with its warning. The built-ins all register
        this way (``tests/test_registry_lookup.py``).

    Examples
    --------
    >>> registering_modules("clawlike.problems")["dam-break"]
    'clawlike.problems.shallow_water'
    """
    if package not in _REGISTERING:
        found: dict[str, set[str]] = {}
        for directory in import_module(package).__path__:
            root = Path(directory)
            for path in sorted(root.rglob("*.py")):
                parts = path.relative_to(root).with_suffix("").parts
                module = ".".join((package, *parts[:-1], *(() if parts[-1] == "__init__"
                                                             else parts[-1:])))
                with open(path, encoding="utf-8") as fh:
                    for match in _REGISTRATION.finditer(fh.read()):
                        found.setdefault(match.group(2), set()).add(module)
        _REGISTERING[package] = {name: next(iter(modules))
                                 for name, modules in found.items() if len(modules) == 1}
    return _REGISTERING[package]


_REGISTERING: dict[str, dict[str, str]] = {}


problems = Registry("problem", "clawlike.problems", "clawlike.problems")
riemann_solvers = Registry("Riemann solver", "clawlike.riemann", "clawlike.riemann")
sources = Registry("source term", "clawlike.sources", "clawlike.sources")

register_problem = problems.register
register_riemann = riemann_solvers.register
register_source = sources.register
