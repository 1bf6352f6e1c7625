"""Identification of the robot's own dynamic parameters: excitation trajectories and IDIM."""
