"""Execute plans in a physics simulator (MuJoCo): the controller of the paper, PD on the
actuated joints plus the planned torques as feed-forward, tracking the continuous plan.

MuJoCo is optional (``pip install 'cimp[sim]'``); it is imported only when a simulation
runs. See ``docs/simulation.md``.
"""

from __future__ import annotations

from cimp.core.errors import CimpError


class SimulatorMissing(CimpError, ImportError):
    """MuJoCo is not installed."""


def require_mujoco():
    """Import and return ``mujoco``, or raise :class:`SimulatorMissing` saying how to install it."""
    try:
        import mujoco
    except ImportError as exc:  # pragma: no cover - depends on the environment
        raise SimulatorMissing(
            "simulation needs MuJoCo, which is not installed: pip install 'cimp[sim]' "
            f"(or pip install mujoco); import failed with: {exc}"
        ) from None
    return mujoco


def __getattr__(name):
    if name in ("simulate", "SimOptions", "SimResult", "Executor", "World"):
        from cimp.sim import simulate as _s

        return getattr(_s, name)
    if name in ("build_mjcf",):
        from cimp.sim import mjcf as _m

        return getattr(_m, name)
    raise AttributeError(name)
