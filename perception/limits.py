"""Bounds on physical input values (docs/DESIGN.md §3), shared by scenario files and push
JSONL: generous for table-top objects, tight enough that MuJoCo builds and simulates them."""

OBJECT_EXTENT_M = (0.002, 2.0)
"""Each box extent, cylinder radius and height, sphere radius."""
MASS_KG = (0.001, 100.0)
FRICTION = (0.01, 5.0)
MAX_COORDINATE_M = 10.0
"""Positions (table centre, objects, push endpoints) lie within this of the world origin."""
