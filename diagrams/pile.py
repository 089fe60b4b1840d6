"""Seeded piles of parts: drop N parts into the bin and simulate until they rest.

``generate_pile(config)`` composes the part list for one of the paper's four pile types
(Fig. 8), samples non-overlapping drop poses above the bin (``models/bins/placement.py``),
simulates a plant with only the bins and the parts until every part moves slower than
``speed_threshold`` and returns the settled poses.  Settled piles are cached in memory
and under ``out/.pile_cache`` keyed by a hash of everything that determines them.

``python -m diagrams.plant_config`` reproduces the contact-model measurement of
``models/parts/README.md`` with ``settle``.
"""

import dataclasses
import hashlib
import json
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from pydrake.math import RigidTransform
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlant, MultibodyPlantConfig
from pydrake.multibody.tree import ModelInstanceIndex
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder

from diagrams.plant_config import cell_plant_config
from models.bins import add_bins, bin_interior_bounds
from models.bins.placement import BinFitError, check_part_fits_bin, drop_poses
from models.parts import PART_LIBRARY, PartSpec, load_user_parts

CACHE_DIR = Path(__file__).resolve().parents[1] / "out" / ".pile_cache"
CACHE_VERSION = 3  # bump when the settling procedure changes
ROOT = Path(__file__).resolve().parents[1]
# the source that shapes a settled pile besides the parts' own files: a change to any of
# them (e.g. the bins' collision geometry) invalidates the cache
PILE_SOURCES = ("diagrams/pile.py", "diagrams/plant_config.py", "models/bins/__init__.py",
                "models/bins/placement.py", "models/bins/generate.py", "models/bins/bin.sdf",
                "models/specs.py")
# The paper's four pile types (Fig. 8) and the part categories each draws from.
PILE_CATEGORIES = {
    "piston_rods": ("piston_rod",),  # (a) identical metal parts
    "mixed_metal": ("metal",),  # (b) mixed metal parts
    "toys": ("plastic", "wood"),  # (c) plastic and wooden toys
    "mix": ("piston_rod", "metal", "plastic", "wood", "user"),  # (d) all available objects
}
PILE_TYPES = tuple(PILE_CATEGORIES)
ESCAPE_DEPTH = 0.05  # a part this far below the bin floor's top has left the bin [m]


class PileError(ValueError):
    """Invalid pile configuration or a part that cannot go into the bin."""


def compose_parts(
    pile_type: str, n_parts: int, specs: dict[str, PartSpec], rng: np.random.Generator
) -> list[str]:
    """Seeded list of ``n_parts`` part names for ``pile_type`` (piston_rods: all rods;
    the others: uniform choice among the parts of the type's categories, in name order)."""
    pool = part_pool(pile_type, specs)
    return [pool[i] for i in rng.integers(len(pool), size=n_parts)]


def part_pool(pile_type: str, specs: dict[str, PartSpec]) -> list[str]:
    """The sorted names of the parts a pile of ``pile_type`` draws from."""
    if pile_type not in PILE_CATEGORIES:
        raise PileError(f"pile.pile_type must be one of {PILE_TYPES}, got {pile_type!r}")
    pool = sorted(n for n, s in specs.items() if s.category in PILE_CATEGORIES[pile_type])
    if not pool:
        raise PileError(f"pile.pile_type {pile_type!r} has no parts to choose from")
    return pool


@dataclass
class PileConfig:
    """How to make one pile (paper Fig. 8)."""

    pile_type: str = "piston_rods"  # one of PILE_TYPES: piston_rods, mixed_metal, toys, mix
    n_parts: int = 8  # number of parts dropped into the bin [-], >= 1
    random_seed: int = 0  # seeds the part choice and the drop poses [-]
    drop_height: float = 0.02  # gap below each dropped part's lowest point [m], >= 0
    settle_time_budget: float = 8.0  # simulated time allowed to settle, per wave [s], > 0
    speed_threshold: float = 0.001  # settled when every part is slower [m/s], > 0
    check_period: float = 0.1  # simulated time between speed checks [s], > 0
    parts_per_wave: int = 8  # parts poured at once; the next wave once they rest [-], >= 1
    time_step: float = 0.002  # plant time step [s], > 0
    # a wave that does not come to rest (e.g. a part thrown over a wall falls for ever: the
    # cell has no floor outside the bins) is dropped again from new poses, drawn from a
    # generator seeded with (random_seed, wave, attempt); the Pile records how often [-]
    max_redrops: int = 3

    def validate(self) -> None:
        if self.pile_type not in PILE_TYPES:
            raise PileError(f"pile.pile_type must be one of {PILE_TYPES}, got {self.pile_type!r}")
        if isinstance(self.n_parts, bool) or not isinstance(self.n_parts, int):
            raise PileError(f"pile.n_parts must be an integer >= 1, got {self.n_parts!r}")
        if self.n_parts < 1:
            raise PileError(f"pile.n_parts must be >= 1, got {self.n_parts}")
        wave = self.parts_per_wave
        if isinstance(wave, bool) or not isinstance(wave, int) or wave < 1:
            raise PileError(f"pile.parts_per_wave must be an integer >= 1, got {wave!r}")
        if self.drop_height < 0:
            raise PileError(f"pile.drop_height must be >= 0 [m], got {self.drop_height}")
        redrops = self.max_redrops
        if isinstance(redrops, bool) or not isinstance(redrops, int) or redrops < 0:
            raise PileError(f"pile.max_redrops must be an integer >= 0, got {redrops!r}")
        for name in ("settle_time_budget", "speed_threshold", "check_period", "time_step"):
            if not getattr(self, name) > 0:
                raise PileError(f"pile.{name} must be > 0, got {getattr(self, name)}")


@dataclass(frozen=True)
class SettleReport:
    settled: bool
    sim_time: float  # simulated time at the end [s]
    max_speed: float  # the fastest part's speed bound at the end [m/s]
    slowest_to_settle: str  # instance name of the fastest part at the end
    wall_time: float  # [s]
    diverged: bool = False  # the simulation produced non-finite values
    escaped: str = ""  # instance name of a part that fell below the bin floor ("" if none)

    @property
    def real_time_factor(self) -> float:
        return self.sim_time / self.wall_time if self.wall_time > 0 else float("inf")


class PileNotSettled(RuntimeError):
    """The pile did not come to rest within its time budget; ``.report`` has the numbers."""

    def __init__(self, config: PileConfig, report: SettleReport):
        what = (
            f"the simulation diverged at t = {report.sim_time:.2f} s"
            if report.diverged
            else f"part {report.escaped} fell out of the bin at t = {report.sim_time:.2f} s"
            if report.escaped
            else f"max part speed {report.max_speed:.3g} m/s ({report.slowest_to_settle}) > "
            f"speed_threshold {config.speed_threshold} m/s"
        )
        super().__init__(
            f"pile {config.pile_type!r} (n_parts={config.n_parts}, seed={config.random_seed}) "
            f"did not settle within settle_time_budget={config.settle_time_budget} s "
            f"(last of {config.max_redrops + 1} drops): {what}"
        )
        self.report = report


@dataclass(eq=False)
class Pile:
    config: PileConfig
    part_names: list[str]  # model instance names, e.g. "part_03_piston_rod"
    specs: list[PartSpec]
    X_WO: list[RigidTransform]  # settled poses of each part's object frame
    settle_time: float  # simulated time until every part was slower than the threshold [s]
    max_speed: float  # at the end [m/s]
    wall_time: float  # wall-clock time of the settling simulation [s]
    from_cache: bool = field(default=False)
    redrops: int = 0  # waves dropped again because they did not come to rest [-]

    @property
    def real_time_factor(self) -> float:
        return self.settle_time / self.wall_time if self.wall_time > 0 else float("inf")


def instance_name(index: int, spec_name: str) -> str:
    return f"part_{index:02d}_{spec_name}"


def add_parts(
    plant: MultibodyPlant, parser: Parser, part_names: list[str], specs: dict[str, PartSpec]
) -> list[ModelInstanceIndex]:
    """Add each named part as a free body in its own model instance "part_XX_<name>"."""
    instances = []
    auto = parser.GetAutoRenaming()
    parser.SetAutoRenaming(True)
    try:
        for i, name in enumerate(part_names):
            if name not in specs:
                raise PileError(f"part {name!r} is not among the known parts {sorted(specs)}")
            added = parser.AddModels(str(specs[name].sdf))
            if len(added) != 1:
                raise PileError(f"{specs[name].sdf}: expected one model, got {len(added)}")
            plant.RenameModelInstance(added[0], instance_name(i, name))
            instances.append(added[0])
    finally:
        parser.SetAutoRenaming(auto)
    return instances


def part_body(plant: MultibodyPlant, instance: ModelInstanceIndex):
    """The single body of a part instance."""
    (index,) = plant.GetBodyIndices(instance)
    return plant.get_body(index)


def settle(
    specs: list[PartSpec],
    X_WO_init: list[RigidTransform],
    config: PileConfig,
    plant_config: MultibodyPlantConfig | None = None,
) -> tuple[list[RigidTransform], SettleReport]:
    """Simulate bins + parts from ``X_WO_init`` until rest or the budget runs out."""
    builder = DiagramBuilder()
    plant, _ = AddMultibodyPlant(plant_config or cell_plant_config(config.time_step), builder)
    parser = Parser(plant)
    add_bins(plant, parser)
    by_name = {s.name: s for s in specs}
    instances = add_parts(plant, parser, [s.name for s in specs], by_name)
    plant.Finalize()
    diagram = builder.Build()
    simulator = Simulator(diagram)
    context = simulator.get_mutable_context()
    plant_context = plant.GetMyMutableContextFromRoot(context)
    bodies = [part_body(plant, m) for m in instances]
    radii = np.array([s.bounding_radius for s in specs])
    for body, X in zip(bodies, X_WO_init):
        plant.SetFreeBodyPose(plant_context, body, X)
    simulator.Initialize()
    start = time.perf_counter()
    below, speeds, t = 0, np.zeros(len(bodies)), 0.0
    diverged, escaped = False, ""
    z_out = bin_interior_bounds()[0][2] - ESCAPE_DEPTH
    while t < config.settle_time_budget - 1e-9:
        t = min(t + config.check_period, config.settle_time_budget)
        try:
            simulator.AdvanceTo(t)
        except RuntimeError:  # non-finite state: report instead of raising inside the loop
            diverged, speeds[:] = True, np.inf
            break
        for k, body in enumerate(bodies):
            V = plant.EvalBodySpatialVelocityInWorld(plant_context, body)
            # Bound on the speed of any point of the part: |v_Bo| + |w| r (Bo at O).
            speeds[k] = np.linalg.norm(V.translational()) + np.linalg.norm(V.rotational()) * (
                radii[k] + np.linalg.norm(specs[k].p_OBcm)
            )
        z = [plant.EvalBodyPoseInWorld(plant_context, b).translation()[2] for b in bodies]
        if min(z) < z_out:  # below the floor: out of the bin, it will never come to rest
            escaped = plant.GetModelInstanceName(instances[int(np.argmin(z))])
            break
        below = below + 1 if speeds.max() < config.speed_threshold else 0
        if below >= 2:  # two consecutive checks: not a momentary apex of a bounce
            break
    wall = time.perf_counter() - start
    X_WO = [] if diverged else [plant.EvalBodyPoseInWorld(plant_context, b) for b in bodies]
    k = int(np.argmax(speeds))
    names = [plant.GetModelInstanceName(m) for m in instances]
    report = SettleReport(below >= 2 and not escaped, t, float(speeds.max()), names[k], wall,
                          diverged, escaped)
    return X_WO, report


def _aabb_W(X_WO: RigidTransform, spec: PartSpec) -> tuple[np.ndarray, np.ndarray]:
    p = X_WO.multiply(spec.hull_points_O.T).T
    return p.min(axis=0), p.max(axis=0)


def _file_hash(path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def _drake_version() -> str:
    try:
        from importlib.metadata import version

        return version("drake")
    except Exception:  # noqa: BLE001 (not installed as a distribution: no version known)
        return ""


def _cache_key(config: PileConfig, specs: list[PartSpec]) -> str:
    blob = json.dumps(
        {
            "version": CACHE_VERSION,
            "config": dataclasses.asdict(config),
            "parts": [[s.name, _file_hash(s.sdf)] for s in specs],
            "plant": repr(cell_plant_config(config.time_step)),
            "bins": repr(bin_interior_bounds()),
            "sources": [_file_hash(ROOT / f) for f in PILE_SOURCES if (ROOT / f).is_file()],
            "drake": _drake_version(),
        },
        sort_keys=True,
    )
    return hashlib.sha256(blob.encode()).hexdigest()[:24]


_MEMORY: dict[str, Pile] = {}


def available_specs(user_parts_dir=None) -> dict[str, PartSpec]:
    specs = dict(PART_LIBRARY)
    if user_parts_dir is not None:
        for s in load_user_parts(user_parts_dir):
            if s.name in specs:
                raise PileError(f"user part {s.name!r} ({s.sdf}) clashes with a library part name")
            specs[s.name] = s
    return specs


def generate_pile(config: PileConfig, user_parts_dir=None, use_cache: bool = True) -> Pile:
    """Drop ``config.n_parts`` parts into the bin and let them settle (deterministic).

    Raises:
        PileError: invalid config or a part that cannot fit the bin.
        PileNotSettled: a wave still moves after ``config.settle_time_budget``.

    Parts are poured in waves of ``config.parts_per_wave``: each wave is dropped on the
    settled parts of the previous ones and the budget applies per wave.
    """
    config.validate()
    config = dataclasses.replace(config)  # the Pile keeps its own copy
    all_specs = available_specs(user_parts_dir)
    rng = np.random.default_rng(config.random_seed)
    names = compose_parts(config.pile_type, config.n_parts, all_specs, rng)
    specs = [all_specs[n] for n in names]
    try:
        for spec in {s.name: s for s in specs}.values():
            check_part_fits_bin(spec, bin_interior_bounds())
    except BinFitError as e:
        raise PileError(str(e)) from e
    key = _cache_key(config, specs)
    if use_cache and key in _MEMORY:
        return _MEMORY[key]
    path = CACHE_DIR / f"{key}.npz"
    if use_cache and path.is_file():
        data = np.load(path)
        pile = Pile(
            config, [instance_name(i, n) for i, n in enumerate(names)], specs,
            [RigidTransform(X) for X in data["X_WO"]], float(data["settle_time"]),
            float(data["max_speed"]), float(data["wall_time"]), from_cache=True,
            redrops=int(data["redrops"]) if "redrops" in data else 0,
        )
        _MEMORY[key] = pile
        return pile
    X_WO, settle_time, wall_time, redrops = [], 0.0, 0.0, 0
    for start in range(0, len(specs), config.parts_per_wave):  # pour in waves
        new = specs[start : start + config.parts_per_wave]
        occupied = [_aabb_W(X, s) for X, s in zip(X_WO, specs)]
        for attempt in range(config.max_redrops + 1):
            # the first drop draws from the pile's generator (the piles that settle at once
            # are unchanged); a new drop from its own, seeded by (seed, wave, attempt)
            gen = rng if attempt == 0 else np.random.default_rng(
                [config.random_seed, start, attempt])
            X_new = drop_poses(new, bin_interior_bounds(), config.drop_height, gen,
                               occupied=occupied)
            X_try, report = settle(specs[: start + len(new)], X_WO + X_new, config)
            settle_time, wall_time = settle_time + report.sim_time, wall_time + report.wall_time
            if report.settled:
                break
            redrops += 1
        if not report.settled:
            raise PileNotSettled(config, report)
        X_WO = X_try
    pile = Pile(
        config, [instance_name(i, n) for i, n in enumerate(names)], specs, X_WO,
        settle_time, report.max_speed, wall_time, redrops=redrops,
    )
    if use_cache:
        CACHE_DIR.mkdir(parents=True, exist_ok=True)
        np.savez(
            path, X_WO=np.array([X.GetAsMatrix4() for X in X_WO]),
            settle_time=pile.settle_time, max_speed=pile.max_speed, wall_time=pile.wall_time,
            redrops=pile.redrops,
        )
        _MEMORY[key] = pile
    return pile


def set_pile_poses(plant: MultibodyPlant, plant_context, instances, pile: Pile) -> None:
    """Put the parts added by ``add_parts(..., pile's names ...)`` at their settled poses."""
    for m, X in zip(instances, pile.X_WO):
        plant.SetFreeBodyPose(plant_context, part_body(plant, m), X)
