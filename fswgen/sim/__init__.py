"""The simulator of the robotic FSW cell (thesis §5.6): flexible-joint plant, controller, sensors."""
