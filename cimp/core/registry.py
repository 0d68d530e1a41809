"""Plugin registry: Python entry points, one group per interface.

Groups are ``cimp.<group>`` for the names in :data:`GROUPS`. Built-in plugins are
declared in cimp's own ``pyproject.toml`` like any third-party plugin; when cimp runs
from a source tree (a checkout, installed or not, or an editable install) that table
is read directly, so the built-ins resolve the same way with or without installation
and never from stale metadata.

Plugins load lazily (a module is imported only when its plugin is asked for) and are
cached. Anywhere a plugin name is accepted, a class may be passed instead.
"""

from __future__ import annotations

import functools
import importlib
import tomllib
from dataclasses import dataclass
from importlib import metadata
from pathlib import Path

from cimp.core.errors import PluginNotFoundError

GROUPS = (
    "robots",
    "dynamics",
    "contacts",
    "relaxations",
    "terrains",
    "transcriptions",
    "solvers",
    "warmstarts",
    "recipes",
    "tasks",
)


@dataclass(frozen=True)
class PluginEntry:
    """One registered plugin: ``name`` in ``group``, loaded from ``value`` (``module:attr``)."""

    group: str
    name: str
    value: str
    distribution: str

    def load(self):
        """Import and return the plugin class."""
        return _load(self.value)


@functools.cache
def _load(value: str):
    module, _, attr = value.partition(":")
    obj = importlib.import_module(module)
    for part in attr.split("."):
        obj = getattr(obj, part)
    return obj


def _source_checkout_entries() -> list[PluginEntry]:
    pyproject = Path(__file__).resolve().parents[2] / "pyproject.toml"
    if not pyproject.is_file():
        return []
    data = tomllib.loads(pyproject.read_text())
    eps = data.get("project", {}).get("entry-points", {})
    out = []
    for group_key, table in eps.items():
        if group_key.startswith("cimp."):
            for name, value in table.items():
                out.append(PluginEntry(group_key[5:], name, value, "cimp"))
    return out


@functools.cache
def _entries() -> dict[str, dict[str, PluginEntry]]:
    table: dict[str, dict[str, PluginEntry]] = {g: {} for g in GROUPS}
    # In a source tree (a checkout or an editable install) pyproject.toml is the truth for
    # the built-ins; installed metadata of cimp itself may be stale there.
    source = _source_checkout_entries()
    for e in source:
        table.setdefault(e.group, {})[e.name] = e
    installed = metadata.entry_points()  # one scan of the installed distributions
    for group in GROUPS:
        for ep in installed.select(group=f"cimp.{group}"):
            dist = ep.dist.name if ep.dist is not None else "?"
            if source and dist == "cimp":
                continue
            table[group][ep.name] = PluginEntry(group, ep.name, ep.value, dist)
    return table


def refresh() -> None:
    """Forget the cached entry-point table (after installing a plugin package at run time)."""
    _entries.cache_clear()


def names(group: str) -> list[str]:
    """Sorted names registered in ``group``."""
    _check_group(group)
    return sorted(_entries()[group])


def entries(group: str | None = None) -> list[PluginEntry]:
    """All registered plugins, optionally of one group."""
    groups = [group] if group else list(GROUPS)
    for g in groups:
        _check_group(g)
    return [e for g in groups for _, e in sorted(_entries()[g].items())]


def register(group: str, name: str, cls) -> None:
    """Register ``cls`` under ``name`` at run time (tests, notebooks).

    Entry points are preferred.
    """
    _check_group(group)
    value = f"{cls.__module__}:{cls.__qualname__}"
    _entries()[group][name] = PluginEntry(group, name, value, "runtime")
    _load.cache_clear()


def resolve(group: str, kind, *, location: str = "kind"):
    """Return the plugin class for ``kind`` in ``group``.

    Parameters
    ----------
    group : str
        One of :data:`GROUPS`.
    kind : str or type
        A registered name, or a class (returned unchanged).
    location : str
        Where ``kind`` came from, for the error message.

    Raises
    ------
    PluginNotFoundError
        ``kind`` is not registered; the message lists the registered names.
    """
    _check_group(group)
    if isinstance(kind, type):
        return kind
    table = _entries()[group]
    if kind not in table:
        raise PluginNotFoundError(
            location, f"unknown {group.removesuffix('s')} kind", value=kind, choices=table
        )
    return table[kind].load()


def kind_name(group: str, cls) -> str:
    """The registered name of ``cls`` in ``group`` (its class name if unregistered)."""
    for e in _entries()[group].values():
        try:
            if e.load() is cls:
                return e.name
        except Exception:  # a broken plugin must not hide the others
            continue
    return cls.__name__


def _check_group(group: str) -> None:
    if group not in GROUPS:
        raise PluginNotFoundError("group", "unknown plugin group", value=group, choices=GROUPS)
