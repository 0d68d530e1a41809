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


#: names this package re-exports from its submodules, imported on first use (MuJoCo and
#: pinocchio load only when a simulation runs). ``simulate`` is not among them: it is the
#: submodule :mod:`cimp.sim.simulate`, whose function of that name runs a plan.
_LAZY = {
    "SimOptions": "cimp.sim.simulate",
    "SimResult": "cimp.sim.simulate",
    "Executor": "cimp.sim.simulate",
    "World": "cimp.sim.simulate",
    "build_mjcf": "cimp.sim.mjcf",
}


def __getattr__(name):
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'cimp.sim' has no attribute {name!r}")
    import importlib

    return getattr(importlib.import_module(module), name)
