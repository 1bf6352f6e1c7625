"""Axial-force control of the robotic FSW cell (thesis chapter 5)."""
