# The cell's gripper with other jaw pads: only the pads' Coulomb coefficient changes
# (models/specs.py GripperSpec.friction, 0.8 in the cell). Drake combines it with the
# steel rod's 0.5 as 2 mu 0.5 / (mu + 0.5).
friction: 2.0
