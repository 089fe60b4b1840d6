"""Keep the fields refit_tilt.py and tests/inertial/test_cell_tilt_priors.py read from
``benchmarks.binpick_phi``'s phi_at_switch.jsonl (session 9).

    python results/session9/strip_switches.py IN.jsonl [IN2.jsonl ...] > OUT.jsonl
"""

import json
import sys

KEEP = ("seed", "index", "part", "t_transfer", "opening", "jaw_insertion", "phi_hat",
        "Sigma_phi", "X_GO_true", "tilt_x_deg", "tilt_y_deg", "logged_angle_err", "success",
        "failure", "placement_mm", "phi_true", "angle_err_true")

for path in sys.argv[1:]:
    for line in open(path):
        if line.strip():
            row = json.loads(line)
            print(json.dumps({k: row[k] for k in KEEP if k in row}))
