"""HyQ: the whole quadruped (free-flying trunk, four 3-joint legs, point feet), from the
``example-robot-data`` package (``pip install 'cimp[robots]'``).

``example-robot-data`` is a data-only wheel: it installs no Python module, only files
under its data prefix (``cmeel.prefix/share/example-robot-data/robots/hyq_description``).
:func:`hyq_description` finds that folder through the installed distribution's file list
(``importlib.metadata``), so no path is hard-coded. The standing pose is the SRDF's
``standing`` group state; the base is then lowered so that the feet are exactly on the
ground.
"""

from __future__ import annotations

import functools
import xml.etree.ElementTree as ET
from importlib import metadata
from pathlib import Path

import yaml

from cimp.core.component import validate_params
from cimp.core.errors import ModelError
from cimp.core.robot import Robot, RobotMetadata

HERE = Path(__file__).resolve().parent
DISTRIBUTION = "example-robot-data"
URDF = "hyq_description/robots/hyq_no_sensors.urdf"
SRDF = "hyq_description/srdf/hyq.srdf"
MISSING = (
    "the HyQ robot needs the 'robots' extra: pip install 'cimp[robots]' "
    "(or pip install example-robot-data==6.0.0)"
)


@functools.cache
def hyq_description() -> tuple[Path, Path]:
    """``(urdf, srdf)``: absolute paths of HyQ's files in the installed
    ``example-robot-data``; raises :class:`~cimp.core.errors.ModelError` with the install
    command when the distribution is absent."""
    try:
        dist = metadata.distribution(DISTRIBUTION)
    except metadata.PackageNotFoundError:
        raise ModelError(MISSING) from None
    found = {}
    for f in dist.files or []:
        posix = Path(str(f)).as_posix()
        for key, tail in (("urdf", URDF), ("srdf", SRDF)):
            if posix.endswith(tail):
                found[key] = Path(dist.locate_file(f)).resolve()
    if set(found) != {"urdf", "srdf"} or not all(p.is_file() for p in found.values()):
        raise ModelError(
            f"{DISTRIBUTION} {dist.version} is installed but has no {URDF} / {SRDF}; {MISSING}"
        )
    return found["urdf"], found["srdf"]


def srdf_pose(srdf: Path, name: str = "standing") -> dict[str, float]:
    """Joint name -> value of the SRDF group state ``name`` (1-DoF joints only; the root
    joint's entry is left out: cimp places the base itself)."""
    root = ET.parse(srdf).getroot()
    for state in root.iter("group_state"):
        if state.get("name") == name:
            out = {}
            for joint in state.iter("joint"):
                values = joint.get("value", "").split()
                if len(values) == 1:
                    out[joint.get("name")] = float(values[0])
            return out
    names = [s.get("name") for s in root.iter("group_state")]
    raise ModelError(f"{srdf}: no group_state {name!r}; states: {', '.join(names)}")


class HyQ(Robot):
    """HyQ (IIT): free-flyer base and twelve actuated joints (``haa``, ``hfe``, ``kfe`` per
    leg ``lf, rf, lh, rh``); point feet ``<leg>_foot`` at the foot-sphere centres.

    Data: the URDF and SRDF of ``example-robot-data`` and ``hyq.yaml`` (contact frames,
    friction, PD gains). The nominal posture is the SRDF ``standing`` state (``Config``
    ``pose`` picks another state); ``nominal_joints`` in ``hyq.yaml`` would override it.
    """

    class Config(Robot.Config):
        pose: str = "standing"
        """SRDF group state used as the nominal posture."""

    def urdf_path(self) -> Path:
        """The URDF in the installed ``example-robot-data``."""
        return hyq_description()[0]

    def metadata_path(self) -> Path:
        """``hyq.yaml`` beside this module."""
        return HERE / "hyq.yaml"

    @functools.cached_property
    def meta(self) -> RobotMetadata:
        """The parameter file with the SRDF pose as the nominal joints."""
        raw = yaml.safe_load(self.metadata_path().read_text())
        pose = srdf_pose(hyq_description()[1], self.config.pose)
        raw["nominal_joints"] = {**pose, **raw.get("nominal_joints", {})}
        return validate_params(RobotMetadata, raw, f"{self.metadata_path()}")


def hyq_available() -> bool:
    """Whether ``example-robot-data`` with HyQ's files is installed."""
    try:
        hyq_description()
    except ModelError:
        return False
    return True
