"""Pure model of the pneumatic parallel-jaw actuator (no Drake systems here).

Each jaw's joint coordinate x is the distance of its inner face from the centre plane
(opening = x_left + x_right).  The valve command selects a target beyond the end stop
(``overdrive`` past the closed or open stop).  A reference x_ref follows the target with a
first-order lag (time constant ``tau_ref``), and each jaw is driven by

    f = clip(k (x_ref - x) + c v_ref, -F, F),      k = F / overdrive,

where F = grip_force and c = jaw_damping is the meter-out flow restriction of the
cylinder, which the plant applies implicitly as joint damping (-c v).  So:
  * free stroke: x tracks x_ref (c v_ref cancels the damping), a first-order lag;
  * stalled on an object (v = 0, x_ref at the target): k (x_t - x) >= k overdrive = F,
    so the jaw presses with exactly F;
  * closed on nothing: the jaws stop at the joint limit (opening_min).
``tau_ref`` is chosen so that a free full stroke reaches 63.2 % (1 - 1/e) of its travel
after ``stroke_time``: the spec's "first-order lag time constant of the stroke".
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from models.gripper.generate import JAW_DAMPING
from models.specs import GRIPPER

OVERDRIVE = 0.002  # (assumed) target beyond the end stop [m]


class PneumaticParameterError(ValueError):
    """A pneumatic gripper parameter outside its valid range."""


class PneumaticTypeError(TypeError):
    """A pneumatic gripper parameter that is not a real number."""


@dataclass(frozen=True)
class PneumaticParams:
    """Parameters of the actuator (defaults from ``specs.GRIPPER`` and the gripper model)."""

    grip_force: float = GRIPPER.grip_force  # per jaw, stalled [N]
    stroke_time: float = GRIPPER.stroke_time  # 63.2 % time of a free full stroke [s]
    opening_min: float = GRIPPER.opening_min  # inner-face distance, closed stop [m]
    opening_max: float = GRIPPER.opening_max  # open stop [m]
    jaw_damping: float = JAW_DAMPING  # the jaw joints' viscous damping [N s/m]
    jaw_mass: float = GRIPPER.jaw_mass  # [kg]
    overdrive: float = OVERDRIVE  # [m]
    time_step: float = 0.002  # update period = the plant's time step [s]

    def __post_init__(self) -> None:
        for name in ("grip_force", "stroke_time", "opening_min", "opening_max",
                     "jaw_damping", "jaw_mass", "overdrive", "time_step"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int | float):
                raise PneumaticTypeError(f"{name} must be a real number, got {value!r}")
            if not (math.isfinite(value) and value > 0.0):
                raise PneumaticParameterError(f"{name} must be finite and > 0, got {value}")
        if self.opening_min >= self.opening_max:
            raise PneumaticParameterError(
                f"opening_min ({self.opening_min} m) must be < opening_max "
                f"({self.opening_max} m)")
        if self.time_step > 0.2 * self.stroke_time:
            raise PneumaticParameterError(
                f"time_step must be <= stroke_time / 5 = {0.2 * self.stroke_time} s, "
                f"got {self.time_step}")
        if not stable(self):
            raise PneumaticParameterError(
                f"time_step {self.time_step} s is too long for the jaw servo "
                f"(stiffness {self.stiffness:.4g} N/m, damping {self.jaw_damping} N s/m, "
                f"jaw mass {self.jaw_mass} kg): the discrete loop would be unstable")

    @property
    def stiffness(self) -> float:
        """k = F / overdrive [N/m]."""
        return self.grip_force / self.overdrive

    @property
    def x_closed(self) -> float:
        return self.opening_min / 2

    @property
    def x_open(self) -> float:
        return self.opening_max / 2

    @property
    def tau_ref(self) -> float:
        """Reference time constant giving 63.2 % of a free full stroke at stroke_time [s]."""
        stroke = self.x_open - self.x_closed
        travel = stroke + self.overdrive
        remaining = travel - (1.0 - math.exp(-1.0)) * stroke
        return self.stroke_time / math.log(travel / remaining)


def stable(p: PneumaticParams) -> bool:
    """Jury test of the discrete jaw loop: explicit spring k, implicit damping c, mass m."""
    h, m, c, k = p.time_step, p.jaw_mass, p.jaw_damping, p.stiffness
    a = m / (m + c * h)
    b = h * k / (m + c * h)
    return h * b < 2.0 + 2.0 * a


def target(p: PneumaticParams, close: bool) -> float:
    """Half-opening target beyond the stop selected by the valve [m]."""
    return p.x_closed - p.overdrive if close else p.x_open + p.overdrive


def step_reference(p: PneumaticParams, x_ref: float, close: bool) -> float:
    """Exact first-order-lag update of x_ref over one time step."""
    x_t = target(p, close)
    return x_t + (x_ref - x_t) * math.exp(-p.time_step / p.tau_ref)


def jaw_force(p: PneumaticParams, x_ref: float, close: bool, x: float) -> float:
    """Actuation force on one jaw along its opening direction [N]."""
    v_ref = (target(p, close) - x_ref) / p.tau_ref
    f = p.stiffness * (x_ref - x) + p.jaw_damping * v_ref
    return min(p.grip_force, max(-p.grip_force, f))
