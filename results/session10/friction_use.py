"""How close the held rod's jaw contacts are to sliding during the transfer (session 10).

    python results/session10/friction_use.py SEED

Runs the campaign's bin-picking trial SEED (``benchmarks.binpick_phi.run_monitored_trial``)
and every 50 ms of the transfer before the switch prints, per jaw-rod hydroelastic patch:
its faces, |F_t| / |F_n| of the patch's net force about its area-weighted normal (a lower
bound of the local traction ratio; the jaw-rod friction coefficient is 2 mu_jaw mu_rod /
(mu_jaw + mu_rod) = 0.615) and the tangential slip speed of the rod against the jaw at the
patch centroid."""

import sys

import numpy as np
from pydrake.systems.framework import EventStatus

from benchmarks.binpick_phi import run_monitored_trial
from diagrams.campaign_trial import TrialSettings
from systems.supervisor.state import Phase


def _velocity_at(plant, pc, body, p_W):
    V = plant.EvalBodySpatialVelocityInWorld(pc, body)
    return V.Shift(p_W - plant.EvalBodyPoseInWorld(pc, body).translation()).translational()


class FrictionMonitor:
    def __init__(self):
        self.cell = None
        self.rows = []
        self._last = -1.0

    def __call__(self, root):
        t = root.get_time()
        sup = self.cell.supervisor.get_state(self.cell.supervisor.GetMyContextFromRoot(root))
        if sup.phase is not Phase.TRANSFER or sup.switched or t < self._last + 0.05:
            return EventStatus.Succeeded()
        self._last = t
        plant = self.cell.plant
        pc = plant.GetMyContextFromRoot(root)
        results = plant.get_contact_results_output_port().Eval(pc)
        inspector = plant.get_geometry_query_input_port().Eval(pc).inspector()
        for i in range(results.num_hydroelastic_contacts()):
            info = results.hydroelastic_contact_info(i)
            surface = info.contact_surface()
            bodies = [plant.GetBodyFromFrameId(inspector.GetFrameId(g))
                      for g in (surface.id_M(), surface.id_N())]
            if not any("jaw" in b.name() for b in bodies):
                continue
            n = sum(surface.area(f) * surface.face_normal(f) for f in range(surface.num_faces()))
            n = n / np.linalg.norm(n)
            F = info.F_Ac_W().translational()
            Fn = float(F @ n)
            c = surface.centroid()

            v = _velocity_at(plant, pc, bodies[0], c) - _velocity_at(plant, pc, bodies[1], c)
            vt = v - (v @ n) * n
            self.rows.append((t, bodies[0].name(), bodies[1].name(), surface.num_faces(),
                              np.linalg.norm(F - Fn * n) / abs(Fn), abs(Fn),
                              1e3 * np.linalg.norm(vt)))
        return EventStatus.Succeeded()


if __name__ == "__main__":
    mon = FrictionMonitor()
    run_monitored_trial(int(sys.argv[1]), mon, TrialSettings())
    print("t [s], patch, faces, |F_t|/|F_n|, |F_n| [N], slip speed [mm/s]")
    for t, a, b, faces, ratio, fn, slip in mon.rows:
        print(f"{t:.3f} {a}-{b} {faces:3d} {ratio:.3f} {fn:5.1f} {slip:.2f}")
