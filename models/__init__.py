"""The cell's models: ``package://bincell/...`` resolves to this directory."""

from __future__ import annotations

from pathlib import Path

MODELS_DIR = Path(__file__).resolve().parent
PACKAGE_NAME = "bincell"
PACKAGE_XML = MODELS_DIR / "package.xml"


def add_package(package_map) -> None:
    """Register ``package://bincell`` in a Drake ``PackageMap`` (idempotent)."""
    if not package_map.Contains(PACKAGE_NAME):
        package_map.AddPackageXml(str(PACKAGE_XML))


def package_url(relative: str) -> str:
    """``package://bincell/<relative>`` for a file below models/."""
    return f"package://{PACKAGE_NAME}/{relative}"


def _use_environment_gripper() -> None:
    """A user's gripper (``models.gripper.user``): replace ``models.specs.GRIPPER`` before
    any other module reads it (every ``from models.specs import GRIPPER`` runs this first)."""
    import os  # noqa: PLC0415

    if os.environ.get("BINCELL_GRIPPER"):
        from models import specs  # noqa: PLC0415
        from models.gripper.user import gripper_from_environment  # noqa: PLC0415

        specs.GRIPPER = gripper_from_environment()


_use_environment_gripper()
