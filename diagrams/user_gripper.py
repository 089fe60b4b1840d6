"""Run a command-line entry point with a user's gripper (``--gripper FILE.yaml``).

The gripper is hardware: one per process, read from ``BINCELL_GRIPPER``
(``models.gripper.user``) when ``models`` is first imported, so that the plant's gripper
model, the planner's kernel and footprints, the pneumatic model and the inertial chain's
gripper subtraction all use the same one.  An entry point given ``--gripper`` validates the
file and, unless this process already runs with it, runs itself again in a child process
with the variable set (campaign workers inherit it) and returns the child's exit code.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

from models.gripper.user import GRIPPER_ENV, GripperSpecError, load_gripper_spec


def rerun_with_gripper(path: Path | None, module: str, argv: list[str] | None) -> int | None:
    """None if the process may go on (no ``path``, or its gripper is ``path`` already);
    else the exit code of ``python -m module argv`` run with the gripper (2 and a message on
    stderr if the file is not a valid gripper)."""
    if path is None:
        return None
    resolved = str(Path(path).resolve())
    if os.environ.get(GRIPPER_ENV) == resolved:
        return None
    try:
        load_gripper_spec(resolved)
    except GripperSpecError as error:
        print(f"error: {error}", file=sys.stderr)
        return 2
    env = dict(os.environ, **{GRIPPER_ENV: resolved})
    args = list(sys.argv[1:] if argv is None else argv)
    return subprocess.run([sys.executable, "-m", module, *args], env=env, check=False).returncode
