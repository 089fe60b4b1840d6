# Unknown-objects experiment (paper Sec. IV-A) on pile type (b) mixed metal parts, Fig. 8.
name: pile_mixed_metal
random_seed: 0          # seeds every random source
mode: unknown           # cleared into the drop bin
grasp: outer            # jaws close on the object
cycles: 8               # pick-and-place cycles [-]
pile:
  pile_type: mixed_metal
  n_parts: 8            # parts dropped into the bin [-]
  drop_height: 0.02     # [m]
  settle_time_budget: 8.0  # [s]
