"""Scenarios: one YAML file per experiment, loaded into a ``Scenario`` dataclass tree.

``load_scenario("default")`` reads ``models/scenarios/default.yaml`` (a path works too).
Every field is commented with its units.  ``random_seed`` at the top level seeds every
random source: the pile uses it directly; every other sub-config with a ``random_seed``
field gets ``scenario.seed_for(<field name>)`` (stable, distinct per name).  Setting a
sub-config's ``random_seed`` in the YAML is an error.  ``cell_options(scenario)`` gives
the ``diagrams.station.CellOptions`` of the cell.

Adding a sub-config (planner, kinect, estimator, ...): define a dataclass with defaults
(no postponed annotations: ``yaml_load_typed`` needs real types) and add one line
``kinect: KinectConfig = field(default_factory=KinectConfig)`` to ``Scenario``; the key
and type checks below walk nested dataclasses generically.  If it needs checks beyond
types, add them to ``validate_scenario``.

Bad input raises ``ScenarioError`` (a ``ValueError``) whose message names the file, the
field (``pile.n_parts``) and what was expected.
"""

import dataclasses
import hashlib
import typing
from dataclasses import dataclass, field
from pathlib import Path

import yaml
from pydrake.common.yaml import yaml_load_typed

from diagrams.kinect import KinectConfig
from diagrams.pile import PileConfig, PileError, available_specs, part_pool
from models.bins import bin_interior_bounds
from models.bins.placement import BinFitError, check_part_fits_bin
from models.parts import PartError
from systems.planner.planner_system import PLANNERS

SCENARIOS_DIR = Path(__file__).resolve().parents[1] / "models" / "scenarios"
MODES = ("known", "unknown")
GRASPS = ("inner", "outer")


class ScenarioError(ValueError):
    """A scenario file or value is invalid (names the field and what was expected)."""


@dataclass
class Scenario:
    """One experiment of the cell (paper Sec. IV)."""

    name: str = "default"  # label used in outputs [-]
    random_seed: int = 0  # seeds every random source of the run [-]
    # "known": piston rods placed in the feeder with the inertial grasp-pose estimate
    # (paper Sec. IV-B); "unknown": objects cleared into the drop bin (Sec. IV-A).
    mode: str = "known"
    grasp: str = "inner"  # "inner" (jaws open in a bore) or "outer" (jaws close on it)
    known_part: str = "piston_rod"  # library part whose f_Q is the reference (known mode)
    cycles: int = 10  # pick-and-place cycles to run [-], >= 1
    # known mode: outer-grasp rearrangements of the pile allowed when no inner grasp is
    # valid, before the run ends no_valid_pose (CellOptions.rearrangements) [-], >= 0
    rearrangements: int = 4
    # gripper-pose planner: "matched-filter" (Algorithm 1, paper Sec. II) or "antipodal"
    # (point-cloud sampler of the manipulation package; outer grasps, mode "unknown")
    planner: str = "matched-filter"
    user_parts_dir: str = ""  # directory of user parts ("" = none); relative to the YAML
    pile: PileConfig = field(default_factory=PileConfig)  # the pile in the bin
    kinect: KinectConfig = field(default_factory=KinectConfig)  # depth sensor chain

    def seed_for(self, component: str) -> int:
        """A stable seed for one component, derived from ``random_seed``."""
        digest = hashlib.sha256(f"{self.random_seed}:{component}".encode()).digest()
        return int.from_bytes(digest[:4], "little")

    @property
    def user_parts_path(self) -> Path | None:
        return Path(self.user_parts_dir) if self.user_parts_dir else None


def _scalar_ok(value, kind) -> bool:
    if kind is bool:
        return isinstance(value, bool)
    if kind is int:
        return isinstance(value, int) and not isinstance(value, bool)
    if kind is float:
        return isinstance(value, int | float) and not isinstance(value, bool)
    if kind is str:
        return isinstance(value, str)
    return True  # other types: left to yaml_load_typed


def check_keys_and_types(raw, schema, where: str, path: str = "") -> None:
    """Unknown keys and wrong scalar types, named by their dotted path."""
    if not isinstance(raw, dict):
        what = path.rstrip(".") or "the document"
        raise ScenarioError(f"{where}: {what} must be a mapping, got {raw!r}")
    hints = typing.get_type_hints(schema)
    names = [f.name for f in dataclasses.fields(schema)]
    for key, value in raw.items():
        dotted = f"{path}{key}"
        if key not in names:
            raise ScenarioError(f"{where}: unknown key {dotted!r}; expected one of {names}")
        kind = hints[key]
        if dataclasses.is_dataclass(kind):
            check_keys_and_types(value, kind, where, dotted + ".")
        elif not _scalar_ok(value, kind):
            raise ScenarioError(
                f"{where}: {dotted} must be of type {kind.__name__}, got {value!r} "
                f"({type(value).__name__})"
            )


def seed_sub_configs(s: Scenario) -> None:
    """pile.random_seed = random_seed; other sub-configs: seed_for(their field name)."""
    for f in dataclasses.fields(s):
        sub = getattr(s, f.name)
        if dataclasses.is_dataclass(sub) and hasattr(sub, "random_seed"):
            sub.random_seed = s.random_seed if f.name == "pile" else s.seed_for(f.name)


def validate_scenario(s: Scenario, where: str = "scenario") -> None:
    """Value checks beyond types (including that every pile part fits the bin)."""
    for f in dataclasses.fields(s):
        sub = getattr(s, f.name)
        if f.name != "pile" and dataclasses.is_dataclass(sub) and hasattr(sub, "validate"):
            try:
                sub.validate()
            except ValueError as e:
                raise ScenarioError(f"{where}: {f.name}: {e}") from e
    if s.mode not in MODES:
        raise ScenarioError(f"{where}: mode must be one of {MODES}, got {s.mode!r}")
    if s.grasp not in GRASPS:
        raise ScenarioError(f"{where}: grasp must be one of {GRASPS}, got {s.grasp!r}")
    if s.cycles < 1:
        raise ScenarioError(f"{where}: cycles must be >= 1, got {s.cycles}")
    if s.rearrangements < 0:
        raise ScenarioError(f"{where}: rearrangements must be >= 0, got {s.rearrangements}")
    if s.planner not in PLANNERS:
        raise ScenarioError(f"{where}: planner must be one of {PLANNERS}, got {s.planner!r}")
    if s.planner == "antipodal" and s.mode == "known":
        raise ScenarioError(f"{where}: planner 'antipodal' plans outer grasps only: use "
                            f"mode 'unknown'")
    try:
        s.pile.validate()
        specs = available_specs(s.user_parts_path)
    except (PileError, PartError) as e:
        raise ScenarioError(f"{where}: {e}") from e
    if s.known_part not in specs:
        raise ScenarioError(
            f"{where}: known_part must be one of {sorted(specs)}, got {s.known_part!r}"
        )
    for name in part_pool(s.pile.pile_type, specs):
        try:
            check_part_fits_bin(specs[name], bin_interior_bounds())
        except BinFitError as e:
            raise ScenarioError(f"{where}: pile.pile_type {s.pile.pile_type!r}: {e}") from e


def load_scenario_text(text: str, where: str = "<string>", base_dir: Path | None = None):
    """Parse, check and validate a scenario from YAML text."""
    try:
        raw = yaml.safe_load(text)
    except yaml.YAMLError as e:
        raise ScenarioError(f"{where}: expected valid YAML ({e})") from e
    raw = {} if raw is None else raw
    check_keys_and_types(raw, Scenario, where)
    for key, value in raw.items():
        if isinstance(value, dict) and "random_seed" in value:
            raise ScenarioError(
                f"{where}: {key}.random_seed is set from the top-level random_seed; remove it"
            )
    try:
        scenario = yaml_load_typed(schema=Scenario, data=text)
    except Exception as e:  # noqa: BLE001 -- pydrake raises RuntimeError/ValueError
        raise ScenarioError(f"{where}: {e}") from e
    seed_sub_configs(scenario)
    if scenario.user_parts_dir and base_dir is not None:
        p = Path(scenario.user_parts_dir)
        scenario.user_parts_dir = str(p if p.is_absolute() else (base_dir / p).resolve())
    validate_scenario(scenario, where)
    return scenario


def scenario_path(name_or_path) -> Path:
    p = Path(name_or_path)
    if p.suffix in (".yaml", ".yml") or p.is_file():
        if not p.is_file():
            raise ScenarioError(f"scenario file {p}: expected an existing YAML file")
        return p
    candidate = SCENARIOS_DIR / f"{name_or_path}.yaml"
    if not candidate.is_file():
        names = sorted(q.stem for q in SCENARIOS_DIR.glob("*.yaml"))
        raise ScenarioError(f"scenario {name_or_path!r}: expected one of {names} or a path")
    return candidate


def load_scenario(name_or_path="default") -> Scenario:
    """Load ``models/scenarios/<name>.yaml`` or a YAML path (see the module docstring)."""
    path = scenario_path(name_or_path)
    return load_scenario_text(path.read_text(), str(path), path.parent)


def cell_options(s: Scenario):
    """The ``diagrams.station.CellOptions`` of a scenario (the cell's builder input)."""
    from diagrams.station import CellOptions  # lazy: the station imports the whole cell

    return CellOptions(
        pile=dataclasses.replace(s.pile),
        mode=s.mode,
        cycles=s.cycles,
        user_parts_dir=s.user_parts_dir or None,
        kinect=dataclasses.replace(s.kinect),
        estimation=s.mode == "known",
        planner=s.planner,
        rearrangements=s.rearrangements,
        random_seed=s.random_seed,
    )


def available_scenarios() -> list[str]:
    return sorted(q.stem for q in SCENARIOS_DIR.glob("*.yaml"))
