"""``run_cell`` with the Cell and the root Context kept for the caller (diagnosis scripts):

    with captured_cell() as cap:
        run_cell(...)          # inside a progress callback: cap["cell"], cap["ctx"]
"""

import contextlib

import diagrams.cell_run as cell_run


@contextlib.contextmanager
def captured_cell():
    cap = {}
    start = cell_run.start_cell

    def spy(*a, **k):
        out = start(*a, **k)
        cap["cell"], _, cap["ctx"] = out
        return out

    cell_run.start_cell = spy
    try:
        yield cap
    finally:
        cell_run.start_cell = start
