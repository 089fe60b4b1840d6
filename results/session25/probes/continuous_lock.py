"""Session 25 probe: does Joint.Lock hold a free body in a continuous plant (the sleeper
locks resting parts' floating joints)?  A 1 kg body under gravity, 0.5 s, CENIC and RK3 in
fixed 2 ms steps, locked or not.

    python results/session25/probes/continuous_lock.py
"""

from pydrake.multibody.plant import AddMultibodyPlantSceneGraph
from pydrake.multibody.tree import SpatialInertia, UnitInertia
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator, SimulatorConfig
from pydrake.systems.framework import DiagramBuilder


def fall(integrator: str, lock: bool) -> float:
    builder = DiagramBuilder()
    plant, _ = AddMultibodyPlantSceneGraph(builder, 0.0)
    plant.AddRigidBody("b", SpatialInertia(1.0, [0, 0, 0], UnitInertia.SolidSphere(0.1)))
    plant.Finalize()
    sim = Simulator(builder.Build())
    ApplySimulatorConfig(SimulatorConfig(integration_scheme=integrator, max_step_size=0.002,
                                         use_error_control=False), sim)
    pc = plant.GetMyMutableContextFromRoot(sim.get_mutable_context())
    if lock:
        plant.get_joint(plant.GetJointIndices()[0]).Lock(pc)
    sim.AdvanceTo(0.5)
    return float(plant.GetPositions(pc)[-1])


if __name__ == "__main__":
    for integrator in ("cenic", "runge_kutta3"):
        print(f"{integrator}: z after 0.5 s free {fall(integrator, False):.4f} m, "
              f"locked {fall(integrator, True):.4f} m")
