"""Configuration: pydantic models of a planning run, validated in two stages.

Stage 1 checks the structure (this module's models, ``extra="forbid"``). Stage 2
resolves every ``{kind, params}`` component through the registry, validates its
``params`` with the plugin's own ``Config`` and builds it — validation is construction:
:func:`parse` and :func:`load` return the built components
(:class:`~cimp.core.pipeline.PlanSetup`), each built once. Errors name the location, the bad value
and the valid choices. Files are YAML or TOML; presets are shipped YAML files found by
name.

Reading is strict: an empty, comment-only or non-mapping file is refused, a key that
appears twice in one YAML mapping is refused with both line numbers, and a parse error
names the file, line and column. :func:`setup` estimates the size of every phase's NLP
before building it and refuses one above :data:`MAX_NLP_VARIABLES`.
"""

from __future__ import annotations

import copy
import json
import math
import os
import re
import tomllib
from pathlib import Path
from typing import Any

import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError

from cimp.core import registry
from cimp.core.component import Positive, config_error_from, validate_params
from cimp.core.errors import ConfigError

PRESETS = Path(__file__).resolve().parents[1] / "presets"

#: the largest NLP (estimated variables of one phase) :func:`setup` lets through; the
#: environment variable ``CIMP_MAX_NLP_VARIABLES`` replaces it. Building takes about 1 ms
#: per variable for HyL (N = 2000: 20 010 variables, ~19 s), so the default refuses
#: problems that would spend minutes in casadi before the first iteration.
MAX_NLP_VARIABLES = 50_000

#: the most values (mappings, lists and scalars, aliases expanded) one YAML document may
#: hold: a guard against alias bombs, far above any real config
MAX_YAML_VALUES = 100_000


class ComponentSpec(BaseModel):
    """``{kind: <registered name>, params: {...}}``."""

    model_config = ConfigDict(extra="forbid")
    kind: str
    params: dict[str, Any] = Field(default_factory=dict)


class PhaseSpec(BaseModel):
    """One phase of a hand-written pipeline. Omitted components take the defaults shown."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)
    name: str = Field(pattern=r"^[A-Za-z0-9][A-Za-z0-9_.-]{0,63}$")
    """Phase name: letters, digits, ``_ . -`` (it names the phase's file,
    ``phase<i>_<name>.json``)."""
    dynamics: ComponentSpec = Field(default_factory=lambda: ComponentSpec(kind="full"))
    contact: ComponentSpec = Field(default_factory=lambda: ComponentSpec(kind="complementarity"))
    relaxation: ComponentSpec = Field(default_factory=lambda: ComponentSpec(kind="scholtes"))
    transcription: ComponentSpec = Field(
        default_factory=lambda: ComponentSpec(kind="backward_euler")
    )
    solver: ComponentSpec = Field(default_factory=lambda: ComponentSpec(kind="ipopt"))
    warmstart: ComponentSpec = Field(default_factory=lambda: ComponentSpec(kind="standing"))
    terrain: ComponentSpec | None = None
    N: int | None = Field(default=None, ge=1)
    """Knot intervals of this phase (default: the task's)."""
    h: Positive | None = None
    """Knot spacing of this phase in s (default: the task's). A phase on another grid than
    the previous one needs the ``resample`` warm start."""
    task_params: dict[str, Any] = Field(default_factory=dict)
    """Task parameters of this phase only, over the task's (e.g. a posture term that only an
    exploring phase carries); validated against the task's parameters like ``N`` and ``h``."""


class PlanConfig(BaseModel):
    """A planning run: robot, terrain, task, and either a recipe or a pipeline."""

    model_config = ConfigDict(extra="forbid")
    robot: ComponentSpec = Field(default_factory=lambda: ComponentSpec(kind="hyl"))
    terrain: ComponentSpec = Field(default_factory=lambda: ComponentSpec(kind="flat"))
    task: ComponentSpec = Field(default_factory=lambda: ComponentSpec(kind="jump"))
    recipe: ComponentSpec | None = None
    pipeline: list[PhaseSpec] | None = Field(default=None, min_length=1)
    description: str = ""


GROUP_OF = {
    "robot": "robots",
    "terrain": "terrains",
    "task": "tasks",
    "recipe": "recipes",
    "dynamics": "dynamics",
    "contact": "contacts",
    "relaxation": "relaxations",
    "transcription": "transcriptions",
    "solver": "solvers",
    "warmstart": "warmstarts",
}


def build(group: str, spec: ComponentSpec | dict, location: str):
    """Instantiate a component from its spec, validating ``params`` with the plugin's Config."""
    if isinstance(spec, dict):
        spec = ComponentSpec(**spec)
    cls = registry.resolve(group, spec.kind, location=f"{location}.kind")
    params = validate_params(cls.Config, spec.params, f"{location}.params")
    return cls(params)


def parse(data: dict, *, source: str = "config"):
    """Validate a plain dictionary and build its components: a
    :class:`~cimp.core.pipeline.PlanSetup` (its ``config`` is the validated
    :class:`PlanConfig`). Raises :class:`ConfigError` naming the first bad entry."""
    return setup(parse_structure(data, source=source))


def parse_structure(data: dict, *, source: str = "config") -> PlanConfig:
    """Stage 1 only: the structure of a config (no component is resolved)."""
    if not isinstance(data, dict):
        raise ConfigError(
            source,
            "a config must be a mapping of robot, terrain, task, recipe, pipeline, description",
            value=data,
        )
    try:
        return PlanConfig.model_validate(data)
    except ValidationError as exc:
        raise config_error_from(exc, PlanConfig, "") from None


def setup(config: PlanConfig):
    """Stage 2: resolve, validate and build every component of ``config`` once
    (:func:`cimp.core.pipeline.build_setup`), then check every phase's grid and the
    estimated size of its NLP (:func:`check_size`) — all before any NLP is built."""
    from cimp.core.pipeline import build_setup

    s = build_setup(config)
    check_size(s)
    return s


def estimate_variables(robot, terrain, dynamics, N: int) -> tuple[int, int]:
    """``(total, per_knot)``: an estimate of the variables of one phase's NLP, ``(N + 1)``
    knots of the dynamics model's state and control blocks plus, per contact frame, the
    force components of every terrain surface and the face weights of every solid. Cheap:
    nothing symbolic is built."""
    import numpy as np

    axes = robot.meta.contact_axes
    per = sum(b.dim for b in dynamics.state_blocks(robot))
    per += sum(b.dim for b in dynamics.control_blocks(robot))
    faces = sum(len(solid.faces(np.zeros(3))) for solid in terrain.solids(axes))
    per += len(robot.contact_frames) * (len(terrain.surfaces(axes)) * len(axes) + faces)
    return (int(N) + 1) * per, per


def max_nlp_variables() -> int:
    """The NLP size limit: ``CIMP_MAX_NLP_VARIABLES`` if set, else :data:`MAX_NLP_VARIABLES`."""
    raw = os.environ.get("CIMP_MAX_NLP_VARIABLES")
    if raw is None:
        return MAX_NLP_VARIABLES
    try:
        value = int(raw)
    except ValueError:
        value = 0
    if value < 1:
        raise ConfigError("CIMP_MAX_NLP_VARIABLES", "must be a positive integer", value=raw)
    return value


def check_size(s) -> None:
    """Refuse a :class:`~cimp.core.pipeline.PlanSetup` whose phases are off their task's
    valid grid or whose estimated NLP (:func:`estimate_variables`) exceeds
    :func:`max_nlp_variables`; the message gives the estimate."""
    limit = max_nlp_variables()
    where = "pipeline" if s.config.pipeline is not None else "recipe"
    for i, phase in enumerate(s.pipeline.phases):
        loc = f"{where}[{i}]" if phase.grid else "task.params"
        task = phase.task_for(s.task) if phase.grid else s.task
        terrain = phase.terrain or s.terrain
        total, per = estimate_variables(s.robot, terrain, phase.dynamics, task.N)
        if total > limit:
            raise ConfigError(
                f"{loc}.N",
                f"phase {phase.name!r} with N = {task.N} knot intervals would build an NLP of "
                f"about {total:,} variables ({per} per knot), above the limit of {limit:,} "
                f"(about {total / 1000:,.0f} s of building); use a shorter horizon, a larger h, "
                "or raise CIMP_MAX_NLP_VARIABLES",
            )


def presets() -> list[str]:
    """Names of the shipped presets."""
    return sorted(p.stem for p in PRESETS.glob("*.yaml"))


#: YAML 1.2 core-schema scalars (PyYAML implements YAML 1.1, where ``1e-3`` is text,
#: ``1:30`` the base-60 integer 90, ``012`` octal 10, ``yes``/``on``/``no`` booleans,
#: ``2026-12-21`` a date and ``=`` a "value" tag it cannot construct)
_BOOL = re.compile(r"^(?:true|True|TRUE|false|False|FALSE)$")
_INT = re.compile(r"^(?:[-+]?[0-9]+|0o[0-7]+|0x[0-9a-fA-F]+)$")
_FLOAT = re.compile(
    r"^(?:[-+]?(?:\.[0-9]+|[0-9]+(?:\.[0-9]*)?)(?:[eE][-+]?[0-9]+)?"
    r"|[-+]?\.(?:inf|Inf|INF)|\.(?:nan|NaN|NAN))$"
)
_YAML11 = tuple(f"tag:yaml.org,2002:{t}" for t in ("bool", "int", "float", "timestamp", "value"))


class _StrictLoader(yaml.SafeLoader):
    """PyYAML's safe loader with YAML 1.2's core-schema numbers and booleans, refusing a
    key that appears twice in one mapping.

    Plain scalars resolve as in YAML 1.2's core schema (PyYAML alone reads YAML 1.1):
    ``1e-3`` and ``+1.5e3`` are numbers, ``1:30``, ``1_000``, ``yes``, ``on``, ``no``,
    ``2026-12-21`` and ``=`` are text, ``012`` is the integer 12; quoted scalars are
    always text.
    """

    yaml_implicit_resolvers = {
        first: [(tag, rx) for tag, rx in resolvers if tag not in _YAML11]
        for first, resolvers in yaml.SafeLoader.yaml_implicit_resolvers.items()
    }

    def construct_yaml_int(self, node):
        text = self.construct_scalar(node)
        if not _INT.match(text):  # an explicit !!int on other text
            raise yaml.constructor.ConstructorError(
                None, None, f"{text!r} is not a YAML 1.2 integer", node.start_mark
            )
        try:
            if text.startswith(("0o", "0x")):
                value = int(text[2:], 8 if text[1] == "o" else 16)
            else:
                value = int(text, 10)
        except ValueError:  # more digits than Python converts
            value = None
        if value is None or value.bit_length() > 63:
            shown = text if len(text) <= 24 else f"{text[:20]}... ({len(text)} characters)"
            raise yaml.constructor.ConstructorError(
                None, None, f"integer {shown} does not fit in 64 bits", node.start_mark
            )
        return value

    def construct_yaml_float(self, node):
        text = self.construct_scalar(node)
        if not (_FLOAT.match(text) or _INT.match(text)):  # an explicit !!float on other text
            raise yaml.constructor.ConstructorError(
                None, None, f"{text!r} is not a YAML 1.2 number", node.start_mark
            )
        low = text.lower()
        if low.endswith(".inf"):
            return -math.inf if low.startswith("-") else math.inf
        if low == ".nan":
            return math.nan
        return float(self.construct_yaml_int(node)) if _INT.match(text) else float(text)

    def construct_yaml_bool(self, node):
        text = self.construct_scalar(node)
        if not _BOOL.match(text):  # an explicit !!bool on other text
            raise yaml.constructor.ConstructorError(
                None, None, f"{text!r} is not a YAML 1.2 boolean", node.start_mark
            )
        return text.lower() == "true"

    def construct_mapping(self, node, deep=False):
        if isinstance(node, yaml.MappingNode):
            seen: dict = {}
            for key_node, _ in node.value:
                if key_node.tag == "tag:yaml.org,2002:merge":
                    continue
                key = self.construct_object(key_node, deep=True)
                try:
                    first = seen.get(key)
                except TypeError:  # an unhashable key: PyYAML reports it below
                    continue
                if first is not None:
                    raise DuplicateKeyError(key, first, key_node.start_mark)
                seen[key] = key_node.start_mark.line + 1
        return super().construct_mapping(node, deep=deep)


_StrictLoader.add_implicit_resolver("tag:yaml.org,2002:bool", _BOOL, list("tTfF"))
_StrictLoader.add_implicit_resolver("tag:yaml.org,2002:int", _INT, list("-+0123456789"))
_StrictLoader.add_implicit_resolver("tag:yaml.org,2002:float", _FLOAT, list("-+.0123456789"))
for _tag, _construct in (
    ("bool", _StrictLoader.construct_yaml_bool),
    ("int", _StrictLoader.construct_yaml_int),
    ("float", _StrictLoader.construct_yaml_float),
):
    _StrictLoader.add_constructor(f"tag:yaml.org,2002:{_tag}", _construct)


def _refuse_tag(loader, node):
    raise yaml.constructor.ConstructorError(
        None, None, f"tag {node.tag.rsplit(':', 1)[-1]!r} is not YAML 1.2 core", node.start_mark
    )


# YAML 1.1 types beyond the core schema (dates, bytes, sets, ordered pairs): a config is
# plain data
for _tag in ("timestamp", "binary", "set", "omap", "pairs"):
    _StrictLoader.add_constructor(f"tag:yaml.org,2002:{_tag}", _refuse_tag)


class DuplicateKeyError(yaml.MarkedYAMLError):
    """A key appears twice in one YAML mapping (PyYAML would keep the last silently)."""

    def __init__(self, key, first_line: int, mark):
        super().__init__(
            problem=f"duplicate key {key!r} (first at line {first_line}, again at line "
            f"{mark.line + 1}); a key may appear once per mapping",
            problem_mark=mark,
        )


def _one_line(text: str) -> str:
    return " ".join(str(text).split())


def parse_yaml(text: str, source: str):
    """Parse YAML ``text`` strictly (:class:`_StrictLoader`); a syntax error, a duplicate
    key or an unsafe tag is a :class:`ConfigError` naming ``source``, the line and the
    column."""
    try:
        data = yaml.load(text, Loader=_StrictLoader)  # noqa: S506 (a SafeLoader subclass)
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        where = f"{source}:{mark.line + 1}:{mark.column + 1}" if mark is not None else source
        what = exc.problem or exc.context or "invalid YAML"
        if exc.context and exc.problem and isinstance(exc, yaml.scanner.ScannerError):
            what = f"{exc.problem} ({exc.context})"
        raise ConfigError(where, f"invalid YAML: {_one_line(what)}") from None
    except yaml.YAMLError as exc:
        raise ConfigError(source, f"invalid YAML: {_one_line(exc)}") from None
    if _count_values(data, MAX_YAML_VALUES) > MAX_YAML_VALUES:
        raise ConfigError(
            source,
            f"holds more than {MAX_YAML_VALUES:,} values (aliases expanded); a config "
            "is small plain data",
        )
    return data


def _count_values(data, limit: int) -> int:
    """Number of values in ``data`` with shared (aliased) parts counted every time, stopping
    once above ``limit``."""
    count, stack = 0, [data]
    while stack and count <= limit:
        item = stack.pop()
        count += 1
        if isinstance(item, dict):
            stack.extend(item.keys())
            stack.extend(item.values())
        elif isinstance(item, list):
            stack.extend(item)
    return count


def parse_toml(text: str, source: str) -> dict:
    """Parse TOML ``text``; a syntax error is a :class:`ConfigError` naming ``source``,
    the line and the column."""
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        msg = str(exc)
        m = re.search(r"\s*\(at line (\d+), column (\d+)\)$", msg)
        if m:
            raise ConfigError(
                f"{source}:{m.group(1)}:{m.group(2)}", f"invalid TOML: {msg[: m.start()]}"
            ) from None
        m = re.search(r"\s*\(at end of document\)$", msg)
        where = f"{source}: end of file" if m else source
        raise ConfigError(where, f"invalid TOML: {msg[: m.start()] if m else msg}") from None


def read_text(path: Path, what: str) -> str:
    """The UTF-8 text of ``path``; a missing file, a folder, an unreadable or a binary
    file is a :class:`ConfigError` naming ``what`` and the path."""
    if not path.exists():
        raise ConfigError(what, "no such file", value=str(path))
    if path.is_dir():
        raise ConfigError(what, "is a folder, not a file", value=str(path))
    try:
        return path.read_text(encoding="utf-8")
    except UnicodeDecodeError as exc:
        raise ConfigError(
            what, f"is not UTF-8 text (byte {exc.start} cannot be decoded)", value=str(path)
        ) from None
    except OSError as exc:
        raise ConfigError(what, f"cannot be read: {exc.strerror}", value=str(path)) from None


def load_raw(source: str | Path) -> dict:
    """Read a YAML/TOML file, or a shipped preset by name, into a dictionary.

    Refused with a :class:`ConfigError`: a missing file (that is not a preset name), a
    folder, a file that is not UTF-8, a syntax error (with line and column), a duplicate
    YAML key, and a document that is empty, holds only comments or is not a non-empty
    mapping (``0``, ``false``, ``[]``, ``{}``)."""
    path = Path(source)
    if not path.exists():
        candidate = PRESETS / f"{source}.yaml"
        if str(source) and candidate.is_file():
            path = candidate
        else:
            raise ConfigError(
                "config", "no such file or preset", value=str(source), choices=presets()
            )
    text = read_text(path, "config")
    data = parse_toml(text, str(path)) if path.suffix == ".toml" else parse_yaml(text, str(path))
    if data is None:
        raise ConfigError(
            str(path),
            "the config is empty (or only comments); a config is a mapping such as "
            "'task: {kind: jump, params: {goal_height: 0.8}}'",
        )
    if not isinstance(data, dict):
        raise ConfigError(
            str(path),
            "a config must be a mapping of robot, terrain, task, recipe, pipeline, description",
            value=data,
        )
    if not data:
        raise ConfigError(str(path), "the config is an empty mapping: it sets nothing")
    return data


def _top_default(part: str, key: str) -> dict:
    """The mapping an override creates for an absent top-level component key."""
    field = PlanConfig.model_fields[part]
    default = field.get_default(call_default_factory=True)
    if isinstance(default, ComponentSpec):
        return {"kind": default.kind}
    if part == "recipe":
        return {"kind": "single"}
    raise ConfigError(f"--set {key}", f"the config has no {part!r} to set entries of")


#: the components of a phase that have a default spec (an override may set their entries)
_PHASE_COMPONENTS = ("dynamics", "contact", "relaxation", "transcription", "solver", "warmstart")


def _param_default(owner, group: str | None, part: str) -> dict:
    """The mapping an override creates for an absent parameter ``part`` of the component
    ``owner`` (a ``{kind, params}`` mapping of ``group``): the parameter's own default
    when that is a component spec (``recipe.params.solver.params.tol=1e-5`` sets the tol
    of the recipe's default solver, IPOPT), else an empty mapping."""
    if not isinstance(owner, dict) or group is None or not isinstance(owner.get("kind"), str):
        return {}
    try:
        cls = registry.resolve(group, owner["kind"])
    except Exception:  # an unknown kind is reported by the validation that follows
        return {}
    field = getattr(getattr(cls, "Config", None), "model_fields", {}).get(part)
    if field is None:
        return {}
    default = field.get_default(call_default_factory=True)
    if isinstance(default, ComponentSpec):
        return {"kind": default.kind, "params": copy.deepcopy(dict(default.params))}
    return {}


def parse_override(item: str) -> tuple[list[str], Any]:
    """``(dotted key parts, value)`` of one ``--set dotted.key=value`` (the value parsed as
    YAML, strictly; errors name the override and the column)."""
    if "=" not in item:
        raise ConfigError("--set", "expected dotted.key=value", value=item)
    key, raw = item.split("=", 1)
    parts = key.strip().split(".")
    if not key.strip() or any(not p.strip() for p in parts):
        raise ConfigError(
            "--set", "the key has an empty part; expected dotted.key=value", value=item
        )
    value = parse_yaml(raw, f"--set {key.strip()}")
    return [p.strip() for p in parts], value


def apply_overrides(data: dict, overrides: list[str]) -> dict:
    """Apply ``dotted.key=value`` overrides (values parsed as YAML) to a config dict;
    list entries are addressed by index (``pipeline.1.solver.kind=sqpmethod``).

    Every intermediate key must exist (or be a component's ``params``), so a typo fails
    with the valid keys of that level listed. A key that names a component left at its
    default (a recipe's ``solver``, a phase's ``solver``, ``transcription``, ...) starts
    from that default spec, so ``recipe.params.solver.params.tol=1.0e-5`` sets the tol of
    the recipe's default IPOPT.
    """
    data = copy.deepcopy(data)
    for item in overrides:
        parts, value = parse_override(item)
        key = ".".join(parts)
        cur = data
        trail = [data]  # the mapping at each level, for a parameter's default below
        for i, part in enumerate(parts[:-1]):
            if isinstance(cur, list):
                if not part.isdigit() or int(part) >= len(cur):
                    raise ConfigError(
                        f"--set {key}", f"{part!r} is not an index of a list of {len(cur)}"
                    )
                cur = cur[int(part)]
            else:
                if part not in cur or (i == 0 and cur[part] is None):
                    if part == "params":
                        cur[part] = {}
                    elif i > 0 and parts[i - 1] == "params":
                        owner = trail[-2] if len(trail) >= 2 else None
                        group = GROUP_OF.get(parts[i - 2]) if i >= 2 else None
                        cur[part] = _param_default(owner, group, part)
                    elif part in PlanConfig.model_fields and i == 0:
                        cur[part] = _top_default(part, key)
                    elif i == 2 and parts[0] == "pipeline" and part in _PHASE_COMPONENTS:
                        # a component the phase leaves at its default: start from that
                        default = PhaseSpec.model_fields[part].get_default(
                            call_default_factory=True
                        )
                        cur[part] = {"kind": default.kind}
                    else:
                        known = [str(k) for k in cur]
                        if i == 2 and parts[0] == "pipeline":
                            known = list(dict.fromkeys([*known, *PhaseSpec.model_fields]))
                        raise ConfigError(f"--set {key}", f"unknown key {part!r}", choices=known)
                cur = cur[part]
            if not isinstance(cur, (dict, list)):
                raise ConfigError(f"--set {key}", f"{part!r} is not a mapping", value=cur)
            trail.append(cur)
        if isinstance(cur, list):
            if not parts[-1].isdigit() or int(parts[-1]) >= len(cur):
                raise ConfigError(
                    f"--set {key}", f"{parts[-1]!r} is not an index of a list of {len(cur)}"
                )
            cur[int(parts[-1])] = value
            continue
        cur[parts[-1]] = value
    return data


def with_recipe(data: dict, kind: str) -> tuple[dict, str | None]:
    """``data`` planned with the recipe ``kind`` (``cimp plan --recipe``), and a note to
    print, or None.

    The config's recipe of the same kind is kept with its params; a recipe of another kind
    is replaced by ``{kind}`` and the note says which params were dropped (they belong to
    the other recipe). A config with a hand-written ``pipeline`` is refused. Apply ``--set``
    overrides after this, so that ``recipe.params`` entries reach (and are validated by)
    the new recipe.
    """
    data = copy.deepcopy(data)
    if data.get("pipeline") is not None:
        raise ConfigError(
            "--recipe", "cannot replace the config's hand-written pipeline", value=kind
        )
    current = data.get("recipe")
    if isinstance(current, dict) and current.get("kind") == kind:
        return data, None
    note = None
    if isinstance(current, dict) and current.get("params"):
        old = current.get("kind")
        note = (
            f"--recipe {kind}: dropped the config's recipe params "
            f"({', '.join(map(str, current['params']))}): they belong to recipe {old!r}, "
            f"not {kind!r}; set them again with --set recipe.params.KEY=VALUE if {kind!r} has them"
        )
    data["recipe"] = {"kind": kind}
    return data, note


def load(source: str | Path, overrides: list[str] | None = None, *, recipe: str | None = None):
    """Load, override, validate and build a config file or preset: a
    :class:`~cimp.core.pipeline.PlanSetup`. ``recipe`` replaces the config's recipe first
    (:func:`with_recipe`; its note is dropped), then ``overrides`` apply."""
    data = load_raw(source)
    if recipe is not None:
        data, _ = with_recipe(data, recipe)
    return parse(apply_overrides(data, overrides or []), source=str(source))


def json_schema() -> dict:
    """JSON schema of the outer config structure (stage 1)."""
    return PlanConfig.model_json_schema()


def dumps(config: PlanConfig) -> str:
    """The validated config as indented JSON (entries left at ``None`` omitted)."""
    return json.dumps(config.model_dump(exclude_none=True), indent=1)
