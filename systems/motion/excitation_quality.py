"""How well a joint motion excites the load's inertial parameters (paper Sec. III-C).

The stacked data matrix [V(t_1); ...; V(t_n)] (6n x 10, Eq. 3, from
``systems.inertial.data_matrix``) over the motion is what the recursive estimator
inverts; its condition number measures the excitation.  Sensor-frame kinematics come from
the pure FK (``sensor_kinematics``).  The columns are optionally scaled by a nominal
parameter magnitude so that the number does not just reflect the units (kg, kg m, kg m^2).
"""

from __future__ import annotations

import numpy as np

from systems.inertial.data_matrix import data_matrix
from systems.motion.kinematics import sensor_kinematics

# Nominal magnitudes of phi for the column scaling: a 0.4 kg part about 0.15 m from S.
NOMINAL_PHI_SCALE = np.array([0.4, 0.06, 0.06, 0.06] + [0.01] * 6)


def stacked_data_matrix(q, v, a, stride: int = 5) -> np.ndarray:
    """(6 n, 10) data matrix over the samples q, v, a (each (T, 6)), every ``stride``-th."""
    q, v, a = (np.asarray(x, dtype=float) for x in (q, v, a))
    rows = [data_matrix(*sensor_kinematics(q[i], v[i], a[i])) for i in range(0, len(q), stride)]
    return np.vstack(rows)


def data_matrix_condition(q, v, a, stride: int = 5, scaled: bool = True) -> float:
    """2-norm condition number of the stacked data matrix over the motion."""
    V = stacked_data_matrix(q, v, a, stride)
    if scaled:
        V = V * NOMINAL_PHI_SCALE
    s = np.linalg.svd(V, compute_uv=False)
    return float(s[0] / s[-1]) if s[-1] > 0 else float("inf")
