"""Evaluations by name (they may read the simulator's true state): perception, support, and the
robot's own pushes."""
