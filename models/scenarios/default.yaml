# The paper's bin-picking experiment (Sec. IV-B): a bin of piston rods (Fig. 8a), picked
# with inner grasps, grasp pose estimated from inertial parameters, placed in the feeder.
name: default
# seed 1 with 6 rods shows the whole cycle and a retry: 3 attempts, 2 rods seated in the
# feeder 0.81 / 0.36 mm from the defined pose; the second attempt's rod (estimate 2.1 deg
# off) lands 5.2 mm off, is set aside as misplaced and the next rod is picked (session 26,
# with the known mode's 3 MPa pads and the rods' ring meshes; session 19, without them:
# 0.79 / 0.71 mm and 1.9 deg).  Statistics over many seeds:
# `python -m diagrams.campaign --experiment bin-picking` (results/session26/).
random_seed: 1          # seeds every random source (pile, sensor noise, ...)
mode: known             # known object: inertial pose estimation and feeder placement
grasp: inner            # jaws open inside the big-end bore (minima of the correlation)
known_part: piston_rod  # reference features f_Q from its geometry ("CAD data")
cycles: 2               # rods seated in the feeder before the run ends [-]
rearrangements: 4       # outer-grasp rearrangements allowed when no inner grasp is valid
pile:
  pile_type: piston_rods  # (a) identical metal parts
  n_parts: 6              # parts dropped into the bin [-]
  drop_height: 0.02       # gap below each dropped part [m]
  settle_time_budget: 8.0 # simulated settling time allowed [s]
  speed_threshold: 0.001  # settled when every part is slower [m/s]
