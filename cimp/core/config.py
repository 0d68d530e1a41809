"""Configuration: pydantic models of a planning run, validated in two stages.

Stage 1 checks the structure (this module's models, ``extra="forbid"``). Stage 2
resolves every ``{kind, params}`` component through the registry, validates its
``params`` with the plugin's own ``Config`` and builds it — validation is construction:
:func:`parse` and :func:`load` return the built components
(:class:`~cimp.core.pipeline.PlanSetup`), each built once. Errors name the location, the bad value
and the valid choices. Files are YAML or TOML; presets are shipped YAML files found by
name.
"""

from __future__ import annotations

import json
import tomllib
from pathlib import Path
from typing import Any

import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError

from cimp.core import registry
from cimp.core.component import config_error_from, validate_params
from cimp.core.errors import ConfigError

PRESETS = Path(__file__).resolve().parents[1] / "presets"


class ComponentSpec(BaseModel):
    """``{kind: <registered name>, params: {...}}``."""

    model_config = ConfigDict(extra="forbid")
    kind: str
    params: dict[str, Any] = Field(default_factory=dict)


class PhaseSpec(BaseModel):
    """One phase of a hand-written pipeline. Omitted components take the defaults shown."""

    model_config = ConfigDict(extra="forbid")
    name: str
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
    h: float | None = Field(default=None, gt=0.0)
    """Knot spacing of this phase in s (default: the task's). A phase on another grid than
    the previous one needs the ``resample`` warm start."""


class PlanConfig(BaseModel):
    """A planning run: robot, terrain, task, and either a recipe or a pipeline."""

    model_config = ConfigDict(extra="forbid")
    robot: ComponentSpec = Field(default_factory=lambda: ComponentSpec(kind="hyl"))
    terrain: ComponentSpec = Field(default_factory=lambda: ComponentSpec(kind="flat"))
    task: ComponentSpec = Field(default_factory=lambda: ComponentSpec(kind="jump"))
    recipe: ComponentSpec | None = None
    pipeline: list[PhaseSpec] | None = None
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
        raise ConfigError(source, "a config must be a mapping", value=type(data).__name__)
    try:
        return PlanConfig.model_validate(data)
    except ValidationError as exc:
        raise config_error_from(exc, PlanConfig, "") from None


def setup(config: PlanConfig):
    """Stage 2: resolve, validate and build every component of ``config`` once
    (:func:`cimp.core.pipeline.build_setup`)."""
    from cimp.core.pipeline import build_setup

    return build_setup(config)


def presets() -> list[str]:
    """Names of the shipped presets."""
    return sorted(p.stem for p in PRESETS.glob("*.yaml"))


def load_raw(source: str | Path) -> dict:
    """Read a YAML/TOML file, or a shipped preset by name, into a dictionary."""
    path = Path(source)
    if not path.is_file():
        candidate = PRESETS / f"{source}.yaml"
        if candidate.is_file():
            path = candidate
        else:
            raise ConfigError(
                "config", "no such file or preset", value=str(source), choices=presets()
            )
    text = path.read_text()
    if path.suffix == ".toml":
        return tomllib.loads(text)
    return yaml.safe_load(text) or {}


def apply_overrides(data: dict, overrides: list[str]) -> dict:
    """Apply ``dotted.key=value`` overrides (values parsed as YAML) to a config dict;
    list entries are addressed by index (``pipeline.1.solver.kind=sqpmethod``).

    Every intermediate key must exist (or be a component's ``params``), so a typo fails
    with the valid keys of that level listed.
    """
    import copy

    data = copy.deepcopy(data)
    for item in overrides:
        if "=" not in item:
            raise ConfigError("--set", "expected dotted.key=value", value=item)
        key, raw = item.split("=", 1)
        value = yaml.safe_load(raw)
        parts = key.strip().split(".")
        cur = data
        for i, part in enumerate(parts[:-1]):
            if isinstance(cur, list):
                if not part.isdigit() or int(part) >= len(cur):
                    raise ConfigError(
                        f"--set {key}", f"{part!r} is not an index of a list of {len(cur)}"
                    )
                cur = cur[int(part)]
                continue
            if part not in cur:
                if part == "params" or (i > 0 and parts[i - 1] == "params"):
                    cur[part] = {}
                elif part in PlanConfig.model_fields and i == 0:
                    cur[part] = {
                        "kind": PlanConfig.model_fields[part]
                        .get_default(call_default_factory=True)
                        .kind
                    }
                else:
                    raise ConfigError(f"--set {key}", f"unknown key {part!r}", choices=list(cur))
            cur = cur[part]
            if not isinstance(cur, (dict, list)):
                raise ConfigError(f"--set {key}", f"{part!r} is not a mapping", value=cur)
        if isinstance(cur, list):
            if not parts[-1].isdigit() or int(parts[-1]) >= len(cur):
                raise ConfigError(
                    f"--set {key}", f"{parts[-1]!r} is not an index of a list of {len(cur)}"
                )
            cur[int(parts[-1])] = value
            continue
        cur[parts[-1]] = value
    return data


def load(source: str | Path, overrides: list[str] | None = None):
    """Load, override, validate and build a config file or preset: a
    :class:`~cimp.core.pipeline.PlanSetup`."""
    return parse(apply_overrides(load_raw(source), overrides or []), source=str(source))


def json_schema() -> dict:
    """JSON schema of the outer config structure (stage 1)."""
    return PlanConfig.model_json_schema()


def dumps(config: PlanConfig) -> str:
    """The validated config as indented JSON (entries left at ``None`` omitted)."""
    return json.dumps(config.model_dump(exclude_none=True), indent=1)
