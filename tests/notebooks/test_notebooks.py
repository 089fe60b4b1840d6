"""Execute the notebooks top to bottom with small settings (BINCELL_SMALL=1) and check what
they computed against the physics and the paper, through a checking cell appended to each.

Each notebook runs in a fresh python3 kernel (nbclient) with its outputs in ``tmp_path``.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import nbformat
import pytest

from models.bins import bin_interior_bounds, inside_box
from models.parts import PART_LIBRARY
from models.specs import GRIPPER

NOTEBOOKS = Path(__file__).resolve().parents[2] / "notebooks"
MARK = "BINCELL_CHECK "


def _kernel_name() -> str:
    """The python3 kernel spec, installed for the user from this interpreter if missing."""
    from jupyter_client.kernelspec import find_kernel_specs

    if "python3" not in find_kernel_specs():
        from ipykernel.kernelspec import install

        install(user=True, kernel_name="python3")
    return "python3"


def execute(name: str, check_source: str, out: Path, timeout: int = 240,
            env: dict | None = None) -> dict:
    """Run notebook ``name`` with ``check_source`` appended (it must print one line
    ``MARK + json``); return that JSON object and fail on any cell error."""
    from nbclient import NotebookClient

    nb = nbformat.read(NOTEBOOKS / name, as_version=4)
    nb.cells.append(nbformat.v4.new_code_cell(check_source))
    env = {"BINCELL_SMALL": "1", "BINCELL_NB_OUT": str(out), **(env or {})}
    saved = {k: os.environ.get(k) for k in env}
    os.environ.update(env)
    try:
        NotebookClient(nb, kernel_name=_kernel_name(), timeout=timeout,
                       resources={"metadata": {"path": str(NOTEBOOKS)}}).execute()
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v
    for output in nb.cells[-1].outputs:
        if output.get("output_type") == "stream":
            for line in output["text"].splitlines():
                if line.startswith(MARK):
                    return json.loads(line[len(MARK):])
    raise AssertionError(f"{name}: the checking cell printed no {MARK!r} line")


def test_planner_notebook_finds_a_pose_inside_the_bin(tmp_path):
    got = execute("01_planner.ipynb", f"""
import json
print("{MARK}" + json.dumps({{
    "status": result.status.value, "accepted": [h.verdict.value for h in result.hypotheses
                                                 ].count("accepted"),
    "n_poses": len(result.poses),
    "p_WG": best.X_WG.translation().tolist(), "width": best.width, "d_a": best.d_a,
    "figs": [(OUT / f).stat().st_size for f in ("fig2.png", "fig3.png")],
    "depth_shape": list(depth.shape), "n_parts": N_PARTS}}))
""", tmp_path)
    assert got["status"] == "found"
    assert got["n_parts"] == 6  # the small setting
    assert 1 <= got["n_poses"] == got["accepted"]
    # the chosen grasp: on a part in the bin, an object the open jaws can close on
    assert inside_box(got["p_WG"], bin_interior_bounds(), margin=0.0)
    assert GRIPPER.opening_min < got["width"] < GRIPPER.opening_max
    assert got["d_a"] > GRIPPER.epsilon_p
    assert all(size > 10_000 for size in got["figs"])  # drawn, not empty


def test_inertial_notebook_switches_and_recovers_the_grasp_angle(tmp_path):
    got = execute("02_inertial.ipynb", f"""
import json
riv = METHODS[0]
print("{MARK}" + json.dumps({{
    "mass": float(log[riv]["phi"][-1][0]), "switched": any(log[riv]["switch"]),
    "J_switch": (log[riv]["J"][log[riv]["switch"].index(True)] if any(log[riv]["switch"])
                 else None), "threshold": cfg.skld.threshold,
    "status": res.status.name, "angle_error": float(angle_error),
    "figs": [(OUT / f).stat().st_size for f in ("phi_convergence.png", "jkl.png",
                                                  "hypotheses.png")]}}))
""", tmp_path)
    rod = PART_LIBRARY["piston_rod"]
    assert got["mass"] == pytest.approx(rod.mass, rel=0.05)
    # the switch latches when J_KL falls below the threshold; J_KL rises again afterwards
    # (the estimate narrows past the reference's widths)
    assert got["switched"] and got["J_switch"] < got["threshold"]
    assert got["status"] in ("UNIQUE", "RESOLVED_BY_IMAGE")
    # the paper reports 2.7 deg mean; a wrong hypothesis would be off by ~180 deg
    assert got["angle_error"] < 10.0
    assert all(size > 5_000 for size in got["figs"])


CELL_CHECK = f"""
import json
print("{MARK}" + json.dumps({{
    "mode": MODE, "n_parts": N_PARTS, "attempts": totals["attempts"],
    "picks": totals["picks"], "end": run.state.end.value,
    "accounting": {{k: v if isinstance(v, int) else len(v)
                    for k, v in run.accounting.items()}},
    "phases": [p.name for c in cycles for p in c.phases],
    "timeline": (OUT / "timeline.png").stat().st_size,
    "recording": (OUT / "recording.html").stat().st_size}}))
"""


def _check_cell(got: dict, mode: str) -> None:
    assert got["mode"] == mode
    acc = got["accounting"]
    assert acc["total"] == got["n_parts"] == 3
    assert sum(v for k, v in acc.items() if k != "total") == acc["total"]
    assert acc["lost"] == 0
    assert got["attempts"] >= 1
    assert {"acquire", "plan", "approach", "grasp"} <= set(got["phases"])
    assert got["picks"] >= 1 and got["end"] == "cycles_done"  # the one pick asked for
    # unknown mode clears into the drop bin, known mode fills the feeder (then the machine)
    assert acc["drop_bin" if mode == "unknown" else "feeder"] >= got["picks"]
    assert got["timeline"] > 5_000 and got["recording"] > 100_000


def test_cell_notebook_runs_a_pick_and_accounts_for_every_part(tmp_path):
    _check_cell(execute("03_cell.ipynb", CELL_CHECK, tmp_path, timeout=600), "unknown")


@pytest.mark.slow
def test_cell_notebook_known_mode(tmp_path):
    """Piston rods into the feeder with the inertial estimate (paper Sec. IV-B)."""
    got = execute("03_cell.ipynb", CELL_CHECK, tmp_path, timeout=900,
                  env={"BINCELL_MODE": "known"})
    _check_cell(got, "known")
