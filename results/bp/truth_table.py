"""Per planner call of a binpick_plans pickle: each hypothesis (pixel, verdict, d_a) and
each part's ground truth (bore centre's pixel, tilt of its bore axis from W_z, height).

    python results/bp/truth_table.py results/bp/plans 7 23
"""
import pickle
import sys

d = sys.argv[1]
for seed in map(int, sys.argv[2:]):
    for i, c in enumerate(pickle.load(open(f"{d}/seed{seed}.pkl", "rb"))):
        print(f"seed {seed} image {i} t {c['t']:.3f} s  {c['status']}")
        for u, v, _, verdict, _, d_a in c["verdicts"]:
            print(f"    hyp ({u:.0f}, {v:.0f}) {verdict}  d_a {1e3 * d_a:.1f} mm")
        for t in c["truth"]:
            print(f"    truth {t['part'][:7]} ({t['u']:.0f}, {t['v']:.0f})"
                  f" tilt {t['tilt_deg']:5.1f} deg  z_W {1e3 * t['z_W']:.0f} mm")
