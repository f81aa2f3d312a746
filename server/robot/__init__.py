"""The robot: the MJCF scene, Pinocchio model, CasADi hand kinematics and contact switches."""
