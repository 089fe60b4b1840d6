"""EstimateAdapter: the inertial chain's outputs as one ``EstimateInfo`` for the supervisor."""

from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import LeafSystem

from systems.inertial.consistency import EstimateStatus
from systems.supervisor.state import EstimateInfo


class EstimateAdapter(LeafSystem):
    """Bundles the SKLD switch, the chosen pose hypothesis and the estimate's status.

    .. pydrake_system::

        name: EstimateAdapter
        input_ports:
        - J_KL
        - switch
        - status
        - features
        output_ports:
        - estimate

    ``J_KL`` (1), ``switch`` (1), ``features`` (8: f_o and the diagonal of Sigma_fo) from
    SkldSwitch; ``status`` (1) the estimator's EstimateStatus.  ``estimate``
    (EstimateInfo): computed on demand; its features only for a CONSISTENT estimate
    (SkldSwitch keeps the last consistent features on its port until the estimator's
    status reads NOT_STARTED, which a reset at the first sample never shows: an attempt
    whose estimate never became consistent logged the previous attempt's features,
    bin-picking seed 133 with 3 MPa pads, results/session18).  The pose hypothesis itself
    (InertialPose's ``X_GO``) goes to the supervisor's own ``X_GO`` input, which it
    evaluates only when it places.
    """

    def __init__(self):
        super().__init__()
        self.J_port = self.DeclareVectorInputPort("J_KL", 1)
        self.switch_port = self.DeclareVectorInputPort("switch", 1)
        self.status_port = self.DeclareVectorInputPort("status", 1)
        self.features_port = self.DeclareVectorInputPort("features", 8)
        self.estimate_port = self.DeclareAbstractOutputPort(
            "estimate", lambda: AbstractValue.Make(EstimateInfo()), self._calc)

    def _calc(self, context, output):
        status = EstimateStatus(int(round(self.status_port.Eval(context)[0])))
        consistent = status is EstimateStatus.CONSISTENT
        J = float(self.J_port.Eval(context)[0])
        f, std = (), ()
        if consistent and self.features_port.HasValue(context):
            x = np.asarray(self.features_port.Eval(context), dtype=float)
            if np.all(np.isfinite(x)):
                f = tuple(float(v) for v in x[:4])
                std = tuple(float(v) for v in np.sqrt(np.clip(x[4:], 0.0, None)))
        output.set_value(EstimateInfo(
            switch=bool(self.switch_port.Eval(context)[0] > 0.5) and consistent,
            J_KL=J if np.isfinite(J) else float("inf"), consistent=consistent,
            features=f, features_std=std))
