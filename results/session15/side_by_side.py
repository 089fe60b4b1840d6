"""The unknown-objects campaign with each planner, side by side (issue 7 section 2).

    python results/session15/side_by_side.py MATCHED_DIR ANTIPODAL_DIR [OUT.json]

Reads the two campaigns' report.json (the same seeds) and prints ``diagrams.campaign.
compare`` of them (success with its 95 % interval, attempts, failures, planning time,
cycle time), as ``--planner both`` writes it to comparison.json."""

import json
import sys
from pathlib import Path

from diagrams.campaign import compare

reports = {name: json.loads((Path(d) / "report.json").read_text())
           for name, d in zip(("matched-filter", "antipodal"), sys.argv[1:3])}
out = compare(reports)
for name, r in reports.items():
    out[name]["failures"] = r.get("failures")
text = json.dumps(out, indent=2)
print(text)
if len(sys.argv) > 3:
    Path(sys.argv[3]).write_text(text + "\n")
