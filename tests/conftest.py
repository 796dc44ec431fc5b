"""Test-wide settings."""

import os

# Offscreen rendering without a display; must be set before MuJoCo creates a GL context.
os.environ.setdefault("MUJOCO_GL", "egl")
