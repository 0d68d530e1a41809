"""Exceptions raised by cimp.

Every error names what is wrong and, where there is a closed set of valid values,
lists them, so a user can fix a config without reading source code.
"""

from __future__ import annotations

from collections.abc import Iterable


class CimpError(Exception):
    """Base class of all cimp errors."""


class ConfigError(CimpError, ValueError):
    """A configuration value is invalid.

    Parameters
    ----------
    location : str
        Dotted path of the offending entry, e.g. ``pipeline[1].solver.kind``.
    message : str
        What is wrong.
    value : object, optional
        The offending value.
    choices : iterable of str, optional
        The valid values, listed in the message.
    """

    def __init__(
        self, location: str, message: str, *, value=None, choices: Iterable[str] | None = None
    ):
        self.location = location
        self.value = value
        self.choices = sorted(choices) if choices is not None else None
        text = f"{location}: {message}" if location else message
        if value is not None:
            text += f" (got {value!r})"
        if self.choices is not None:
            valid = ", ".join(self.choices) if self.choices else "(none registered)"
            text += f"; valid choices: {valid}"
        super().__init__(text)


class PluginNotFoundError(ConfigError, LookupError):
    """No plugin of the requested name is registered in a group."""


class PluginUnavailableError(CimpError, RuntimeError):
    """A plugin is registered but cannot be used on this machine (missing dependency)."""


class ModelError(CimpError):
    """A robot model cannot be handled (unsupported joint, missing frame, ...)."""


class SolveFailed(CimpError, RuntimeError):
    """A pipeline phase did not converge.

    The partial :class:`~cimp.core.plan.Plan` (last iterate) and the diagnosis are kept
    on the exception so nothing computed is lost.
    """

    def __init__(self, message: str, *, plan=None, diagnosis=None, plans=None):
        super().__init__(message)
        self.plan = plan
        self.diagnosis = diagnosis
        self.plans = plans or []


class PlanFormatError(CimpError, ValueError):
    """A plan file (``plan.json``) or plan object is not a valid plan: a key of the
    ``plan.json`` contract is missing, has the wrong type or shape, or holds a non-finite
    number where only finite ones are valid. The message starts with ``not a valid plan:``
    and names the key (``q[3][1]``, ``contacts.foot.force``, ...)."""

    def __init__(self, message: str):
        super().__init__(f"not a valid plan: {message}")
