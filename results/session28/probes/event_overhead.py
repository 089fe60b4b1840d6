"""Session 28 probe: Drake's own cost per Python periodic event, in a Diagram of N empty
LeafSystems (an unrestricted update with an abstract state, a discrete update, a publish),
CPU per 2 ms step over 2 s of simulated time.

    python results/session28/probes/event_overhead.py
"""

import time

from pydrake.common.value import AbstractValue
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder, EventStatus, LeafSystem


class Shared:
    def __deepcopy__(self, memo):  # as the cell's immutable states: copies share it
        return self


class Empty(LeafSystem):
    def __init__(self, kind: str):
        super().__init__()
        if kind == "unrestricted":
            self.DeclareAbstractState(AbstractValue.Make(Shared()))
            self.DeclarePeriodicUnrestrictedUpdateEvent(0.002, 0.0, self._nothing2)
        elif kind == "discrete":
            self.DeclareDiscreteState(6)
            self.DeclarePeriodicDiscreteUpdateEvent(0.002, 0.0, self._nothing2)
        else:
            self.DeclarePeriodicPublishEvent(0.002, 0.0, self._nothing1)

    def _nothing2(self, context, state):
        return EventStatus.Succeeded()

    def _nothing1(self, context):
        return EventStatus.Succeeded()


def main() -> None:
    for kind in ("unrestricted", "discrete", "publish"):
        for n in (1, 10, 20):
            builder = DiagramBuilder()
            for _ in range(n):
                builder.AddSystem(Empty(kind))
            simulator = Simulator(builder.Build())
            simulator.Initialize()
            c0 = time.process_time()
            simulator.AdvanceTo(2.0)
            per_step = (time.process_time() - c0) / 1000
            print(f"{kind:12s} {n:2d} systems: {1e3 * per_step:.3f} ms a step, "
                  f"{1e6 * per_step / n:.1f} us a system")


if __name__ == "__main__":
    main()
