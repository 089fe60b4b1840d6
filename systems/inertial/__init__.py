"""Inertial grasp-pose estimation during the transfer (paper Sec. III).

Pure cores: :mod:`.data_matrix` (Eq. 3), :mod:`.estimators` (RLS / RIV / RTLS),
:mod:`.consistency`, :mod:`.pose` (Eqs. 5-6 and disambiguation), :mod:`.skld` (scaled
unscented transform and Eq. 7), :mod:`.reference` (gripper and piston-rod parameters).
LeafSystems: :mod:`.estimator_system`, :mod:`.pose_system`, :mod:`.skld_system`.
"""
