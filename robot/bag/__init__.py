"""The deformable bag world: flex cloth mesh, physics settings, world builder."""

from robot.bag.mesh import BAG_MESH, BagMesh, BagMeshConfig
from robot.bag.physics import BAG_PHYSICS, MATERIALS, SOFT, STIFF, BagMaterial, BagPhysics
from robot.bag.world import SIDES, BagScene, BagWorld, Sphere

__all__ = ["BAG_MESH", "BAG_PHYSICS", "MATERIALS", "SIDES", "SOFT", "STIFF", "BagMaterial",
           "BagMesh", "BagMeshConfig", "BagPhysics", "BagScene", "BagWorld", "Sphere"]
