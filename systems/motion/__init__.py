"""Robot motion: analytic IK, the jerk-limited OTG, excitation, tracking, gripper driver.

Public API (see each module):
  * ``kinematics``: ``fk_flange/fk_sensor/fk_gripper(q) -> X (4x4)``, ``X_FS``, ``X_FG``,
    ``sensor_kinematics(q, v, a) -> (a_S, g_S, w_S, alpha_S)``.
  * ``ik``: ``solve_ik_flange(X_WF, q_now)``, ``solve_ik_gripper(X_WG, q_now) -> IkResult``
    (status, q, solutions, message), ``solve_ik_or_raise`` (``UnreachablePoseError``).
  * ``otg_core``: ``JointTarget.position(q, seq, v, excitation, straight, a)``,
    ``JointTarget.along(path, seq)``, ``JointTarget.velocity(v, seq)``, ``MotionLimits``,
    ``OtgState``, ``OtgPlanner.step``, ``OtgPlanner.excitation_of`` (the fitted amplitudes).
  * ``path``: ``JointPath`` (IK spline of a straight line, followed by a 1-D profile),
    ``path_limits``, ``reachable_speed``.
  * ``otg``: ``OtgController`` LeafSystem (input ``target``; outputs ``q_desired``,
    ``v_desired``, ``a_desired``, ``state_desired``, ``target_reached``, ``status``).
  * ``excitation``: ``ExcitationParams``, ``default_excitation``, ``estimation_excitation``
    (the cell's, fitted into the transfer), ``fit_scale``; ``excitation_quality``:
    ``data_matrix_condition(q, v, a)``.
  * ``arm_control``: ``prepare_arm_pd(plant, robot)`` (before Finalize),
    ``add_arm_controller(builder, plant, robot, cfg, q0) -> ArmController``.
  * ``gripper_driver``: ``GripperDriver`` LeafSystem, ``GripperState``.
  * ``primitives``: ``approach``, ``close``, ``depart``, ``transfer``, ``place``,
    ``open_gripper``, ``retreat`` -> ``Primitive`` (waypoints, targets(seq0), gripper).
"""
