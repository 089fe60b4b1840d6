# The paper's unknown-objects experiment (Sec. IV-A): a mix of all available objects
# (Fig. 8d), outer grasps, cleared into the drop bin.
name: unknown_objects
random_seed: 0          # seeds every random source
mode: unknown           # no model: place at the drop bin position only
grasp: outer            # jaws close on the object (maxima of the correlation)
cycles: 10              # pick-and-place cycles [-]
pile:
  pile_type: mix        # (d) a mix of all available objects
  n_parts: 10           # parts dropped into the bin [-]
  drop_height: 0.02     # [m]
  settle_time_budget: 8.0  # [s]
