"""The perception ablation `--perception oracle`: what a real robot never has.

With it the camera's segments are the renderer's object ids, and every perceived object
keeps its true mass, friction and centre of mass; `perception.mode: ground_truth` gives the
true geometry too. It reads the simulated world, so the executive holds one only when the
user asked for it, and every report names it.
"""

from perception.scene import Scene
from planner.execution.sim_world import SimWorld

__all__ = ["OracleSensor"]


class OracleSensor:
    """The renderer's labels and the true scene, for the ablation only."""

    def __init__(self, world: SimWorld) -> None:
        self._world = world

    def true_scene(self) -> Scene:
        """The objects on the table as they truly are."""
        return self._world.visible_scene()

    def camera(self):
        """(world, data) the head camera renders, for the oracle segmentation's labels."""
        self._world.sync_camera()
        return self._world.camera_world, self._world.camera_data
