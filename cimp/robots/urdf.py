"""``urdf``: a robot given by explicit file paths in its config (no code needed)."""

from __future__ import annotations

from pathlib import Path

from cimp.core.robot import Robot


class UrdfRobot(Robot):
    """A robot given by explicit file paths in its config.

    Example config: ``{kind: urdf, params: {urdf: legs.urdf, metadata: legs.yaml}}``.
    """

    class Config(Robot.Config):
        urdf: Path
        """Path of the URDF."""
        metadata: Path
        """Path of the YAML parameter file (see :class:`~cimp.core.robot.RobotMetadata`)."""

    def urdf_path(self) -> Path:
        """The configured URDF path, absolute."""
        return Path(self.config.urdf).resolve()

    def metadata_path(self) -> Path:
        """The configured parameter-file path, absolute."""
        return Path(self.config.metadata).resolve()
