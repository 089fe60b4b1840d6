"""Diagnosis (session 11): why a bin-picking trial ends ``no_valid_pose`` before any
attempt: session 9's ``end_verdicts.py`` run on the bin-picking trials (the end reason and
the last plan's hypotheses by verdict, with the d_a [mm] of those too shallow).

    python results/session11/binpick_end_verdicts.py SEED [SEED ...]
"""

import runpy
import sys
from pathlib import Path

if __name__ == "__main__":
    script = Path(__file__).resolve().parents[1] / "session9" / "end_verdicts.py"
    runpy.run_path(str(script))["main"]([int(a) for a in sys.argv[1:]], "bin-picking")
