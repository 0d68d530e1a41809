"""The base of every plugin: an immutable component built from a pydantic ``Config``.

A component's configuration is its serialisation: ``{kind: <registered name>,
params: <Config fields>}``. Unknown keys are rejected (``extra="forbid"``), so a typo
fails loudly with the valid keys listed.
"""

from __future__ import annotations

import abc
from typing import Annotated, Any, ClassVar

from pydantic import BaseModel, ConfigDict, Field, ValidationError

from cimp.core.errors import ConfigError

#: a float that must be finite: NaN, ``inf`` and ``-inf`` are refused
Finite = Annotated[float, Field(allow_inf_nan=False)]
#: a finite float > 0
Positive = Annotated[float, Field(gt=0.0, allow_inf_nan=False)]
#: a finite float >= 0
NonNegative = Annotated[float, Field(ge=0.0, allow_inf_nan=False)]


class Params(BaseModel):
    """Base class of plugin parameter models: frozen, unknown keys forbidden, and every
    float finite (``allow_inf_nan=False``: NaN and infinities are refused at validation,
    so they never reach an NLP). A field where infinity means something documented opts
    out with ``Annotated[float, Field(allow_inf_nan=True)]``."""

    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


def validate_params(
    model: type[BaseModel], params: dict | BaseModel | None, location: str
) -> BaseModel:
    """Validate ``params`` against ``model``, turning pydantic errors into :class:`ConfigError`.

    The message names the dotted location of the first bad entry, the bad value and,
    for unknown keys, the valid keys.
    """
    if isinstance(params, model):
        return params
    if isinstance(params, BaseModel):
        params = params.model_dump()
    try:
        return model.model_validate(params or {})
    except ValidationError as exc:
        raise config_error_from(exc, model, location) from None


def config_error_from(exc: ValidationError, model: type[BaseModel], location: str) -> ConfigError:
    """Translate the first error of a pydantic ``ValidationError`` into a :class:`ConfigError`."""
    err = exc.errors()[0]
    loc = ".".join(
        ([location] if location else [])
        + [str(p) if not isinstance(p, int) else f"[{p}]" for p in err["loc"]]
    )
    loc = loc.replace(".[", "[")
    if err["type"] == "extra_forbidden":
        sub = _submodel(model, err["loc"][:-1])
        keys = list(sub.model_fields) if sub is not None else None
        return ConfigError(loc, "unknown key", choices=keys)
    if err["type"] == "missing":
        return ConfigError(loc, "required key is missing")
    value = err.get("input")
    msg = err["msg"].removeprefix("Value error, ")
    return ConfigError(loc, msg, value=value)


def _submodel(model, path):
    cur = model
    for part in path:
        if isinstance(part, int):
            continue
        field = getattr(cur, "model_fields", {}).get(part)
        if field is None:
            return None
        ann = field.annotation
        for cand in (ann, *getattr(ann, "__args__", ())):
            for c in (cand, *getattr(cand, "__args__", ())):
                if isinstance(c, type) and issubclass(c, BaseModel):
                    cur = c
                    break
            else:
                continue
            break
        else:
            return None
    return cur


# An ABC on purpose, although it declares no abstract method itself: ABCMeta is what
# makes the @abstractmethod of every component interface binding on its subclasses.
class Component(abc.ABC):  # noqa: B024
    """Base class of all plugins (an :class:`abc.ABC`).

    Subclasses set ``group`` (the registry group) and a nested ``Config`` (a
    :class:`Params` subclass). ``Component(config)`` accepts a ``Config`` instance, a
    ``dict`` or keyword arguments, validates them, and stores the result as
    ``self.config``. Components do not change after construction: anything a component
    builds for a particular robot or NLP (casadi Functions, solver instances) lives in a
    separate data object that the caller keeps (see ``create_data`` of the interfaces),
    and a class that leaves an ``@abstractmethod`` unimplemented cannot be instantiated.
    """

    group: ClassVar[str] = ""

    class Config(Params):
        pass

    def __init__(self, config: BaseModel | dict | None = None, /, **params: Any):
        if config is not None and params:
            raise TypeError("pass either a Config/dict or keyword parameters, not both")
        raw = config if config is not None else params
        self.config = validate_params(type(self).Config, raw, f"{self.group or 'component'}.params")

    @classmethod
    def available(cls) -> tuple[bool, str]:
        """Whether the plugin can run on this machine, and why not if it cannot."""
        return True, ""

    def key(self) -> str:
        """A string identifying this component by value (class and config): equal keys
        mean interchangeable components, so data built for one serves the other."""
        import json

        cls = type(self)
        return json.dumps(
            [f"{cls.__module__}:{cls.__qualname__}", self.config.model_dump(mode="json")],
            sort_keys=True,
            default=str,
        )

    def __eq__(self, other) -> bool:
        return isinstance(other, Component) and self.key() == other.key()

    def __hash__(self) -> int:
        return hash(self.key())

    def spec(self) -> dict:
        """The ``{kind, params}`` dictionary that rebuilds this component."""
        from cimp.core import registry

        return {
            "kind": registry.kind_name(self.group, type(self)),
            "params": self.config.model_dump(),
        }

    def __repr__(self) -> str:
        fields = ", ".join(f"{k}={v!r}" for k, v in self.config.model_dump().items())
        return f"{type(self).__name__}({fields})"
