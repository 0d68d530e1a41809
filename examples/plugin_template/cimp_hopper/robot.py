"""The planar hopper robot plugin: a URDF and a metadata file, nothing else."""

from __future__ import annotations

from pathlib import Path

from cimp.core.robot import Robot

DATA = Path(__file__).resolve().parent / "data"


class Hopper(Robot):
    """A planar Raibert-style hopper: a 3-DoF planar floating base (``base_x``,
    ``base_z``, ``base_pitch``), an actuated ``hip`` (leg angle relative to the body) and
    an actuated prismatic ``leg`` (leg length), with the point foot ``foot``.

    Data: ``data/hopper.urdf`` and ``data/hopper.yaml`` (parameters in the README).
    """

    def urdf_path(self) -> Path:
        return DATA / "hopper.urdf"

    def metadata_path(self) -> Path:
        return DATA / "hopper.yaml"
