"""The campaign's per-attempt verdicts agree with where the parts ended (seed 64 of the
unknown-objects campaign, rods: in session 5 attempt 0 was counted missed_drop_bin while
the rod it carried lay in the drop bin; the part checked was a neighbour the depart had
flung up, lying back in the bin).  Slow: one full 6-part trial (~1-2.5 min)."""

from __future__ import annotations

import pytest

from diagrams.campaign_trial import TrialSettings, cell_options_for
from diagrams.cell_run import run_cell

pytestmark = pytest.mark.slow


def test_every_part_in_the_drop_bin_is_a_success_and_every_success_is_there():
    run = run_cell(cell_options_for("unknown-objects", 64, TrialSettings()), None,
                   max_time=90.0, record=False)
    recs = run.state.records
    succeeded = {r.part for r in recs if r.success}
    assert set(run.accounting["drop_bin"]) == succeeded, (
        [(r.index, r.part, r.success, r.failure) for r in recs], run.accounting)
    assert not any(r.failure == "missed_drop_bin" for r in recs)
