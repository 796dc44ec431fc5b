"""A floating pushing hand shaped like ARMAR-6's: a palm box and two finger paddles.

The hand is a mocap body (kinematic: it moves exactly as commanded, however hard the
objects push back). Its frame sits at the centre of the palm's front face, with local
x the push direction (the palm faces +x), y sideways and z up. Every geom lies behind
that face (x <= 0), so placing the frame at the push endpoint e stops the palm at e.
"""

from dataclasses import dataclass

import mujoco

from perception.scene import TABLE
from robot.physics import PHYSICS, PhysicsConfig, apply_contact

HAND_BODY = "push_hand"


@dataclass(frozen=True)
class HandGeometry:
    """Box extents of the hand's collision geoms (full extents, m), in the hand frame."""

    palm_size_m: tuple[float, float, float] = (0.02, 0.09, 0.10)
    """Thickness along the push, width, height: the palm of ARMAR-6's hand."""
    finger_size_m: tuple[float, float, float] = (0.015, 0.042, 0.08)
    """One paddle for index+middle and one for ring+little finger, hanging below the palm."""
    finger_gap_m: float = 0.006
    """Gap between the two paddles; they sit symmetric about the hand's x-z plane."""
    friction: float = 0.5
    """Sliding friction of the hand (rubber-padded fingers on cardboard)."""

    @property
    def half_width_m(self) -> float:
        """Half the lateral extent of the hand (m)."""
        return max(self.palm_size_m[1], 2 * self.finger_size_m[1] + self.finger_gap_m) / 2

    @property
    def depth_m(self) -> float:
        """Extent along the push direction, behind the front face (m)."""
        return max(self.palm_size_m[0], self.finger_size_m[0])

    @property
    def z_range_m(self) -> tuple[float, float]:
        """Lowest and highest point of the hand relative to its frame (m)."""
        palm_half_z = self.palm_size_m[2] / 2
        return (-palm_half_z - self.finger_size_m[2], palm_half_z)

    def boxes(self) -> list[tuple[str, tuple[float, float, float], tuple[float, float, float]]]:
        """(name, centre in the hand frame, full extents) of each collision box."""
        (px, _, pz), (fx, fy, fz) = self.palm_size_m, self.finger_size_m
        finger_y = (fy + self.finger_gap_m) / 2
        finger_z = -pz / 2 - fz / 2
        return [
            ("palm", (-px / 2, 0.0, 0.0), self.palm_size_m),
            ("fingers_left", (-fx / 2, finger_y, finger_z), self.finger_size_m),
            ("fingers_right", (-fx / 2, -finger_y, finger_z), self.finger_size_m),
        ]


ARMAR6_HAND = HandGeometry()

PADDLE_HAND = HandGeometry(palm_size_m=(0.02, 0.044, 0.08), finger_size_m=(0.015, 0.02, 0.02),
                           finger_gap_m=0.004)
"""ARMAR-6's hand as its push skill holds it (fingers down and closed: a 4.4 cm wide
paddle), for predictions and for the floating hand that stands in for the robot. Against
the robot's own pushes on the default scene its predictions of the pushed object were
off by a median 4.5 cm, the 9 cm open hand's (`ARMAR6_HAND`) by 6.5 cm."""


def add_hand(
    spec: mujoco.MjSpec, hand: HandGeometry = ARMAR6_HAND, physics: PhysicsConfig = PHYSICS
) -> str:
    """Adds the hand as a mocap body to `spec` (parked high above the scene); returns its name.

    The hand does not collide with the table: with its fingers hanging below the palm,
    a push at the height of a flat object's centre would otherwise scrape the table top.
    """
    body = spec.worldbody.add_body(name=HAND_BODY, mocap=True, pos=[0.0, 0.0, 10.0])
    for name, centre, size in hand.boxes():
        geom = body.add_geom(
            name=f"{HAND_BODY}_{name}", type=mujoco.mjtGeom.mjGEOM_BOX,
            pos=list(centre), size=[s / 2 for s in size], rgba=[0.25, 0.25, 0.3, 1.0],
        )
        apply_contact(geom, hand.friction, physics)
    spec.add_exclude(bodyname1=HAND_BODY, bodyname2=TABLE)
    return HAND_BODY


def strip_visual_assets(spec: mujoco.MjSpec) -> None:
    """Removes textures and materials: they cost 90 % of compile time and no physics."""
    for geom in spec.geoms:
        geom.material = ""
    for material in list(spec.materials):
        spec.delete(material)
    for texture in list(spec.textures):
        spec.delete(texture)
