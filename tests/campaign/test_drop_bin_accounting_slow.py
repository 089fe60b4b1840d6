"""The campaign's per-attempt verdicts agree with where the parts ended (seed 64 of the
unknown-objects campaign, rods: in session 5 attempt 0 was counted missed_drop_bin while
the rod it carried lay in the drop bin; the part checked was a neighbour the depart had
flung up, lying back in the bin).  Attempts 0 and 3 lift two rods together (the F/T reads
0.74 and 0.77 kg, a rod is 0.39): the second rod of attempt 0 falls back into the bin, that
of attempt 3 comes along into the drop bin and is logged as delivered with the held one.
Slow: one full 6-part trial (~35 s - 2.5 min)."""

from __future__ import annotations

import pytest

from diagrams.campaign_trial import TrialSettings, cell_options_for
from diagrams.cell_run import run_cell
from diagrams.station import PART_LIBRARY
from systems.supervisor.records import summarize

pytestmark = pytest.mark.slow


def test_every_part_in_the_drop_bin_is_a_success_or_delivered_with_one():
    run = run_cell(cell_options_for("unknown-objects", 64, TrialSettings()), None,
                   max_time=90.0, record=False)
    recs = [r for r in run.state.records if r.kind == "pick"]
    succeeded = {r.part for r in recs if r.success}
    along = [p for r in recs if r.success for p in r.also_delivered]
    info = ([(r.index, r.part, r.success, r.failure, r.carried_with, r.also_delivered,
              r.load_kg) for r in recs], run.accounting)
    assert sorted(run.accounting["drop_bin"]) == sorted(succeeded | set(along)), info
    assert not succeeded & set(along), info  # no part counted twice
    assert not any(r.failure == "missed_drop_bin" for r in recs), info
    # a part delivered along was lifted with the held one: the F/T saw two parts' weight
    for r in recs:
        if r.also_delivered:
            assert r.load_kg > 1.5 * PART_LIBRARY["piston_rod"].mass, info
    assert summarize(run.state.records, run.sim_time)["parts_delivered_along"] == len(along), info
