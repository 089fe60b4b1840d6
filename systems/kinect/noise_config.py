"""Configuration of the Kinect noise model: every switch and parameter, with units."""

import math
from dataclasses import dataclass, field

from models.specs import KINECT
from systems.kinect.errors import (
    KinectValueError,
    require_int_at_least,
    require_positive,
    require_probability,
)

DEG = math.pi / 180.0


@dataclass
class ThermalDriftConfig:
    """Slow depth bias and scale of a warming-up Kinect (Fiedler & Mueller 2012), (assumed).

    Each frame, bias and scale relax towards their end values with ``time_constant`` and
    take a random-walk step; they start from the ``*_start`` values at time 0.
    """

    enabled: bool = True
    bias_start: float = 0.003  # depth bias at power-on [m]
    bias_end: float = 0.0  # depth bias after warm-up [m]
    scale_start: float = 0.002  # relative depth scale error at power-on [-]
    scale_end: float = 0.0  # relative depth scale error after warm-up [-]
    time_constant: float = 1200.0  # warm-up time constant [s]
    bias_walk: float = 2e-5  # random-walk density of the bias [m/sqrt(s)]
    scale_walk: float = 2e-5  # random-walk density of the scale [1/sqrt(s)]

    def validate(self) -> None:
        require_positive("drift.time_constant", self.time_constant, "s")
        for name in ("bias_walk", "scale_walk"):
            if not getattr(self, name) >= 0.0:
                raise KinectValueError(f"drift.{name} must be >= 0, got {getattr(self, name)}")


@dataclass
class KinectNoiseConfig:
    """Switches and parameters of every noise effect (the switches turn an effect off)."""

    axial: bool = True  # axial Gaussian noise
    quantization: bool = True  # disparity quantisation
    lateral: bool = True  # lateral jitter at depth edges
    shadows: bool = True  # IR projector shadows
    dropouts: bool = True  # grazing-surface and edge speckle dropouts
    z_min: float = KINECT.z_min  # nearest valid depth [m]
    z_max: float = KINECT.z_max  # farthest valid depth [m]
    baseline: float = KINECT.baseline  # projector offset along image +x [m]
    disparity_subpixel: float = KINECT.disparity_subpixel  # disparity steps per px [1/px]
    sigma_z0: float = 0.0012  # constant term of sigma_z [m]
    sigma_z2: float = 0.0019  # quadratic coefficient of sigma_z [1/m]
    sigma_z_ref: float = 0.4  # reference depth of the quadratic term [m]
    sigma_grazing: float = 0.0001  # grazing term coefficient [m^1.5]
    lateral_sigma_px: float = KINECT.lateral_edge_noise_px  # lateral jitter at edges [px]
    edge_jump: float = 0.01  # second difference of depth that marks a discontinuity [m]
    edge_band_px: int = 2  # half-width of the band around depth edges [px]
    edge_dropout_probability: float = 0.15  # speckle dropout probability in the band [-]
    grazing_angle_start: float = 70.0 * DEG  # dropout probability 0 below this [rad]
    grazing_angle_full: float = 85.0 * DEG  # dropout probability 1 above this [rad]
    drift: ThermalDriftConfig = field(default_factory=ThermalDriftConfig)

    def validate(self) -> None:
        require_positive("z_min", self.z_min, "m")
        require_positive("z_max", self.z_max, "m")
        if not self.z_min < self.z_max:
            raise KinectValueError(f"z_min < z_max required [m], got {self.z_min}, {self.z_max}")
        require_positive("baseline", self.baseline, "m")
        require_positive("disparity_subpixel", self.disparity_subpixel, "1/px")
        require_positive("sigma_z0", self.sigma_z0, "m")
        require_positive("edge_jump", self.edge_jump, "m")
        require_int_at_least("edge_band_px", self.edge_band_px, 0)
        require_probability("edge_dropout_probability", self.edge_dropout_probability)
        if not 0.0 < self.grazing_angle_start < self.grazing_angle_full <= math.pi / 2:
            raise KinectValueError("grazing angles must satisfy 0 < start < full <= pi/2 [rad], "
                                   f"got {self.grazing_angle_start}, {self.grazing_angle_full}")
        if self.lateral_sigma_px < 0 or self.sigma_z2 < 0 or self.sigma_grazing < 0:
            raise KinectValueError("lateral_sigma_px, sigma_z2 and sigma_grazing must be >= 0")
        self.drift.validate()
