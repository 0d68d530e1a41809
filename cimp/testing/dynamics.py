"""Conformance check of :class:`cimp.dynamics.spatial.SymbolicModel` against pinocchio.

:func:`check_symbolic_model` evaluates every symbolic quantity through a
``casadi.Function`` at seeded random states and compares it with pinocchio's own
algorithm for the same model.
"""

from __future__ import annotations

import casadi as ca
import numpy as np
import pinocchio as pin

from cimp.dynamics.spatial import SymbolicModel

_INFINITE_LIMIT = 1e100  # pinocchio marks "no limit" with +-DBL_MAX


def _finite_limits(model: pin.Model):
    """Position limits with missing (infinite) bounds replaced by [-1, 1]."""
    lower = np.array(model.lowerPositionLimit, dtype=float)
    upper = np.array(model.upperPositionLimit, dtype=float)
    lower[~np.isfinite(lower) | (np.abs(lower) > _INFINITE_LIMIT)] = -1.0
    upper[~np.isfinite(upper) | (np.abs(upper) > _INFINITE_LIMIT)] = 1.0
    return lower, upper


def _functions(sym: SymbolicModel, frames: list[str]):
    """Named casadi Functions of every checked quantity."""
    nq, nv, nf = sym.nq, sym.nv, len(frames)
    q, q1 = ca.SX.sym("q", nq), ca.SX.sym("q1", nq)
    v, a, dv = ca.SX.sym("v", nv), ca.SX.sym("a", nv), ca.SX.sym("dv", nv)
    forces = ca.SX.sym("f", 3, nf)
    f_ext = {name: forces[:, k] for k, name in enumerate(frames)}
    placements = [sym.frame_placement(q, name) for name in frames]
    return {
        "rnea": ca.Function("rnea", [q, v, a], [sym.rnea(q, v, a)]),
        "rnea_fext": ca.Function("rnea_fext", [q, v, a, forces], [sym.rnea(q, v, a, f_ext)]),
        "mass_matrix": ca.Function("mass_matrix", [q], [sym.mass_matrix(q)]),
        "nonlinear_effects": ca.Function(
            "nonlinear_effects", [q, v], [sym.nonlinear_effects(q, v)]
        ),
        "gravity": ca.Function("gravity", [q], [sym.gravity(q)]),
        "com": ca.Function("com", [q], [sym.com(q)]),
        "centroidal_map": ca.Function("centroidal_map", [q], [sym.centroidal_map(q)]),
        "centroidal_momentum": ca.Function(
            "centroidal_momentum", [q, v], [sym.centroidal_momentum(q, v)]
        ),
        "integrate": ca.Function("integrate", [q, dv], [sym.integrate(q, dv)]),
        "difference": ca.Function("difference", [q, q1], [sym.difference(q, q1)]),
        "frame_rotation": ca.Function("frame_rotation", [q], [r for r, _ in placements]),
        "frame_translation": ca.Function("frame_translation", [q], [p for _, p in placements]),
        "frame_jacobian": ca.Function(
            "frame_jacobian", [q], [sym.frame_jacobian(q, n) for n in frames]
        ),
        "frame_velocity": ca.Function(
            "frame_velocity", [q, v], [sym.frame_velocity(q, v, n) for n in frames]
        ),
    }


def _pinocchio_fext(model, data, frame_ids, forces):
    """Joint-local ``pin.Force`` list of world-axes forces applied at frame origins.

    Needs ``data.oMf`` up to date.
    """
    fext = [pin.Force.Zero() for _ in range(model.njoints)]
    for fid, force in zip(frame_ids, forces, strict=True):
        frame = model.frames[fid]
        local = pin.Force(data.oMf[fid].rotation.T @ force, np.zeros(3))  # frame axes, frame origin
        fext[frame.parentJoint] += frame.placement.act(local)  # joint axes, joint origin
    return fext


class _Errors:
    """Worst error of each quantity and where it occurred."""

    def __init__(self):
        self.worst: dict[str, tuple[float, int, str]] = {}

    def add(self, quantity, sample, ours, reference, detail=""):
        ours, reference = np.asarray(ours, dtype=float), np.asarray(reference, dtype=float)
        if ours.shape != reference.shape:
            ours = ours.reshape(reference.shape)
        err = float(np.max(np.abs(ours - reference))) if reference.size else 0.0
        if np.isnan(err):
            err = float("inf")
        if quantity not in self.worst or err > self.worst[quantity][0]:
            self.worst[quantity] = (err, sample, detail)


def check_symbolic_model(
    model: pin.Model, *, n_samples: int = 100, seed: int = 0, atol: float = 1e-9, frames=None
) -> dict:
    """Compare :class:`SymbolicModel` of ``model`` with pinocchio at random states.

    At ``n_samples`` seeded random states (``q`` from ``pinocchio.randomConfiguration``
    within the position limits, infinite limits replaced by [-1, 1]; standard normal
    ``v``, ``a``, ``tau``, tangent steps and external forces) the casadi results are
    compared with ``pin.rnea`` (without and with external forces at every checked
    frame), ``pin.crba`` (symmetrized), ``pin.aba`` (against ``solve(M, tau - c)``),
    ``pin.nonLinearEffects``, ``pin.computeGeneralizedGravity``, the frame placements,
    ``pin.getFrameJacobian(..., LOCAL_WORLD_ALIGNED)``, the frame velocities,
    ``pin.centerOfMass``, ``pin.computeCentroidalMap``,
    ``pin.computeCentroidalMomentum``, ``pin.integrate``, ``pin.difference`` and
    ``pin.neutral``.

    Parameters
    ----------
    model : pinocchio.Model
        Model to check.
    n_samples : int
        Number of random states.
    seed : int
        Seed of numpy's generator and of pinocchio's (``pin.seed``).
    atol : float
        Largest accepted absolute error of any entry.
    frames : list of str, optional
        Frames whose placement, Jacobian and velocity are checked and which receive
        external forces; all frames of the model by default.

    Returns
    -------
    dict of str to float
        Largest absolute error of each quantity over all samples (and frames).

    Raises
    ------
    AssertionError
        Naming each quantity whose error exceeds ``atol``, with the sample (and frame)
        of its largest error.
    """
    if frames is None:
        frames = [f.name for f in model.frames]
    frames = list(dict.fromkeys(frames))
    sym = SymbolicModel(model)
    fn = _functions(sym, frames)
    frame_ids = [model.getFrameId(name) for name in frames]
    data = model.createData()
    rng = np.random.default_rng(seed)
    pin.seed(seed)
    lower, upper = _finite_limits(model)
    nv = model.nv
    errors = _Errors()
    errors.add("neutral", -1, sym.neutral(), pin.neutral(model))

    for k in range(n_samples):
        q = pin.randomConfiguration(model, lower, upper)
        q_other = pin.randomConfiguration(model, lower, upper)
        v, a, tau, dv = (rng.standard_normal(nv) for _ in range(4))
        forces = rng.standard_normal((len(frames), 3))

        errors.add("rnea", k, fn["rnea"](q, v, a), pin.rnea(model, data, q, v, a))
        pin.framesForwardKinematics(model, data, q)
        fext = _pinocchio_fext(model, data, frame_ids, forces)
        ours = fn["rnea_fext"](q, v, a, forces.T)
        errors.add("rnea_fext", k, ours, pin.rnea(model, data, q, v, a, fext))

        mass = np.array(fn["mass_matrix"](q))
        ref = pin.crba(model, data, q)
        errors.add("mass_matrix", k, mass, np.triu(ref) + np.triu(ref, 1).T)
        nle = np.array(fn["nonlinear_effects"](q, v)).ravel()
        errors.add("nonlinear_effects", k, nle, pin.nonLinearEffects(model, data, q, v))
        errors.add("aba", k, np.linalg.solve(mass, tau - nle), pin.aba(model, data, q, v, tau))
        errors.add("gravity", k, fn["gravity"](q), pin.computeGeneralizedGravity(model, data, q))

        errors.add("com", k, fn["com"](q), pin.centerOfMass(model, data, q))
        errors.add(
            "centroidal_map", k, fn["centroidal_map"](q), pin.computeCentroidalMap(model, data, q)
        )
        ref = pin.computeCentroidalMomentum(model, data, q, v).vector
        errors.add("centroidal_momentum", k, fn["centroidal_momentum"](q, v), ref)

        errors.add("integrate", k, fn["integrate"](q, dv), pin.integrate(model, q, dv))
        errors.add("difference", k, fn["difference"](q, q_other), pin.difference(model, q, q_other))

        pin.forwardKinematics(model, data, q, v)
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        rotations, translations = fn["frame_rotation"](q), fn["frame_translation"](q)
        jacobians, velocities = fn["frame_jacobian"](q), fn["frame_velocity"](q, v)
        if len(frames) == 1:
            rotations, translations = [rotations], [translations]
            jacobians, velocities = [jacobians], [velocities]
        for i, (name, fid) in enumerate(zip(frames, frame_ids, strict=True)):
            placement = data.oMf[fid]
            errors.add("frame_rotation", k, rotations[i], placement.rotation, name)
            errors.add("frame_translation", k, translations[i], placement.translation, name)
            ref = pin.getFrameJacobian(model, data, fid, pin.LOCAL_WORLD_ALIGNED)
            errors.add("frame_jacobian", k, jacobians[i], ref, name)
            ref = pin.getFrameVelocity(model, data, fid, pin.LOCAL_WORLD_ALIGNED).linear
            errors.add("frame_velocity", k, velocities[i], ref, name)

    failures = [
        f"  {quantity}: max abs error {err:.3e} at sample {sample}"
        + (f", frame {detail!r}" if detail else "")
        for quantity, (err, sample, detail) in errors.worst.items()
        if not err <= atol
    ]
    if failures:
        raise AssertionError(
            f"symbolic model of {model.name!r} differs from pinocchio (atol {atol:g}, "
            f"{n_samples} samples, seed {seed}):\n" + "\n".join(failures)
        )
    return {quantity: err for quantity, (err, _, _) in errors.worst.items()}
