"""Grids of config overrides: ``KEY=VALUES`` axes, their product or zip, and repeats.

An axis is written like a ``--set`` override whose value is a list or a range:

* ``task.params.goal_height=0.8,0.85,0.9`` — the listed values (each read as YAML, so
  ``true``, ``null`` and ``{kind: uno}`` work as in ``--set``);
* ``task.params.goal_height=0.75:0.95:0.01`` — ``start:stop:step``, ``stop`` included when
  it lies on the grid (within 1e-9 of a step), values rounded to 12 significant digits so
  that ``0.1 * 3`` reads as ``0.3`` in configs, plan files and job keys.

:func:`expand` gives the points: the Cartesian product of the axes, or with ``zip`` the
axes paired entry by entry (equal lengths required).
"""

from __future__ import annotations

import itertools
import json
import math
from dataclasses import dataclass

import yaml

from cimp.core.config import parse_yaml
from cimp.core.errors import ConfigError


@dataclass(frozen=True)
class Axis:
    """One swept key and its values."""

    key: str
    values: tuple

    def overrides(self) -> list[str]:
        """``key=value`` overrides, one per value (values written back as YAML flow)."""
        return [f"{self.key}={_dump(v)}" for v in self.values]


def _dump(value) -> str:
    """``value`` as YAML flow text that the config's YAML 1.2 reading gives back."""
    if isinstance(value, float):
        return _flow(value)
    text = yaml.safe_dump(value, default_flow_style=True).strip().removesuffix("...").strip()
    if parse_yaml(text, "--grid") == value:
        return text
    # PyYAML writes YAML 1.1: text it leaves unquoted that YAML 1.2 reads as a number
    # ("1e-3", "09"), at any depth: every string quoted instead
    return _flow(value)


def _flow(value) -> str:
    """YAML 1.2 flow text of plain data, every string double-quoted (JSON's escapes)."""
    if value is None or isinstance(value, bool):
        return {None: "null", True: "true", False: "false"}[value]
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if math.isnan(value):
            return ".nan"
        if math.isinf(value):
            return ".inf" if value > 0 else "-.inf"
        return repr(value)
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, list):
        return "[" + ", ".join(_flow(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{" + ", ".join(f"{_flow(k)}: {_flow(v)}" for k, v in value.items()) + "}"
    raise ConfigError("--grid", "a value that is not plain data", value=value)


def _number(text: str, item: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise ConfigError("--grid", f"range bound {text!r} is not a number", value=item) from None
    if not math.isfinite(value):
        raise ConfigError("--grid", f"range bound {text!r} is not finite", value=item)
    return value


def parse_axis(item: str, *, max_values: int = 100_000) -> Axis:
    """Parse ``KEY=VALUES`` (see the module docstring)."""
    if "=" not in item:
        raise ConfigError("--grid", "expected KEY=VALUES (a,b,c or start:stop:step)", value=item)
    key, raw = (s.strip() for s in item.split("=", 1))
    if not key or not raw:
        raise ConfigError("--grid", "expected KEY=VALUES (a,b,c or start:stop:step)", value=item)
    flow = raw.lstrip().startswith(("{", "["))
    if not (raw.count(":") == 2 and not flow) and any(
        ":" in v and not v.startswith(("{", "[")) for v in _split(raw)
    ):  # a colon outside a range is refused, not read as text (PyYAML's YAML 1.1: 90)
        raise ConfigError(
            "--grid", "a range is start:stop:step (three numbers), a list a,b,c", value=item
        )
    if raw.count(":") == 2 and not flow:
        start, stop, step = (_number(t, item) for t in raw.split(":"))
        if step <= 0:
            raise ConfigError("--grid", "a range step must be > 0", value=item)
        if stop < start:
            raise ConfigError("--grid", "a range needs start <= stop", value=item)
        n = int(math.floor((stop - start) / step + 1e-9)) + 1
        if n > max_values:
            raise ConfigError(
                "--grid", f"the range has {n} values (at most {max_values})", value=item
            )
        values = tuple(float(f"{start + i * step:.12g}") for i in range(n))
    else:
        # the config's own YAML reading (YAML 1.2 numbers: 1e-3 is a number)
        values = tuple(parse_yaml(v, f"--grid {key}") for v in _split(raw))
    if not values:
        raise ConfigError("--grid", "no values", value=item)
    return Axis(key, values)


def _split(raw: str) -> list[str]:
    """Split on commas outside brackets and braces."""
    out, depth, cur = [], 0, ""
    for ch in raw:
        if ch in "[{":
            depth += 1
        elif ch in "]}":
            depth -= 1
        if ch == "," and depth == 0:
            out.append(cur)
            cur = ""
        else:
            cur += ch
    out.append(cur)
    return [s.strip() for s in out if s.strip()]


def expand(axes: list[Axis], *, zip_axes: bool = False) -> list[list[str]]:
    """The grid points as lists of ``key=value`` overrides, in a fixed order (the first axis
    varies slowest)."""
    if not axes:
        return [[]]
    keys = [a.key for a in axes]
    dup = sorted({k for k in keys if keys.count(k) > 1})
    if dup:
        raise ConfigError("--grid", f"key given twice: {', '.join(dup)}")
    columns = [a.overrides() for a in axes]
    if zip_axes:
        lengths = {a.key: len(a.values) for a in axes}
        if len(set(lengths.values())) > 1:
            raise ConfigError(
                "--zip",
                "zipped axes need the same number of values",
                value=", ".join(f"{k}: {n}" for k, n in lengths.items()),
            )
        return [list(p) for p in zip(*columns)]
    return [list(p) for p in itertools.product(*columns)]
