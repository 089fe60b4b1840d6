import json
import math

from systems.supervisor.records import CycleRecord, PhaseRecord, summarize


def _cycle(i, t0, t1, success=True, failure=""):
    return CycleRecord(index=i, success=success, failure=failure, t_start=t0, t_end=t1,
                       phases=[PhaseRecord("approach", t0, t0 + 0.5)])


def test_summary_totals_and_rates():
    cycles = [_cycle(0, 0.0, 4.0), _cycle(1, 4.0, 5.0, False, "slip"), _cycle(2, 5.0, 8.0)]
    s = summarize(cycles, sim_time_s=8.0)
    assert s["attempts"] == 3 and s["picks"] == 2
    assert math.isclose(s["success_rate"], 2 / 3)
    assert math.isclose(s["mean_cycle_s"], 3.5)
    assert math.isclose(s["picks_per_hour"], 3600 / 3.5)
    assert s["failures"] == {"slip": 1}


def test_json_has_no_nan():
    c = _cycle(0, 0.0, 1.0)
    text = json.dumps(c.to_json(), allow_nan=False)  # raises if a NaN slipped through
    assert json.loads(text)["angle_error_deg"] is None
    assert json.loads(text)["cycle_s"] == 1.0
    json.dumps(summarize([], 0.0), allow_nan=False)
