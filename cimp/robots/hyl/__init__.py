"""HyL: one HyQ leg on a vertical rail, cimp's reference robot (paper-era parameters)."""

from __future__ import annotations

from pathlib import Path

from cimp.core.robot import Robot

HERE = Path(__file__).resolve().parent


class HyL(Robot):
    """HyL: a 1-D floating base (the vertical ``slider``) and two actuated joints, ``hfe``
    and ``kfe``, with a point foot ``foot``. Data: ``hyl.urdf`` and ``hyl.yaml``."""

    def urdf_path(self) -> Path:
        return HERE / "hyl.urdf"

    def metadata_path(self) -> Path:
        return HERE / "hyl.yaml"
