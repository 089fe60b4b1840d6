# A user's gripper: any GripperSpec field (models/specs.py), missing ones keep the cell's
# defaults.  Run the cell with it:  python -m diagrams.cell --gripper models/gripper/examples/long_jaws.yaml
# This one: 80 mm jaws (reach 20 mm deeper), a wider stroke and a stronger cylinder; the
# closed jaws still fit the piston rod's 36 mm big-end bore, so both modes work.
jaw_size: [0.012, 0.014, 0.080]   # x (motion axis), y, z (length) [m]
jaw_mass: 0.065                    # each [kg]
opening_min: 0.005                 # between the inner jaw faces [m]
opening_max: 0.080                 # [m]
grip_force: 80.0                   # per jaw [N]
epsilon_p: 0.015                   # min approach depth d_a of a valid pose [m]
