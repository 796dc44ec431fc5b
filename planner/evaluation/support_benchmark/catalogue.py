"""Household objects of the benchmark scenes: nominal sizes of packages and cans as found on a
kitchen table (the KIT-SR scenes hold tea, cereal and cookie boxes, cans, cups and big boxes).

Each draw scales the nominal extents by ±15 % and picks the mass from a typical density, so
no two objects of a kind are alike.
"""

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class ObjectKind:
    """A kind of household object: nominal size and the density range of its contents."""

    name: str
    shape: str
    """`box` or `cylinder`."""
    size_m: tuple[float, ...]
    """Box: extents lying on its largest face (x >= y >= z); cylinder: [radius, height]."""
    density_kg_m3: tuple[float, float]
    flat: bool = False
    """Long and low: can overhang a supporter (a plank in the top-down patterns)."""


SMALL = (
    ObjectKind("tea", "box", (0.140, 0.075, 0.065), (150.0, 300.0)),
    ObjectKind("vitamins", "box", (0.100, 0.055, 0.050), (200.0, 400.0)),
    ObjectKind("filters", "box", (0.120, 0.090, 0.080), (100.0, 200.0)),
    ObjectKind("muffins", "box", (0.150, 0.120, 0.060), (150.0, 300.0)),
    ObjectKind("sponge", "box", (0.090, 0.060, 0.030), (50.0, 150.0)),
    ObjectKind("cookies", "box", (0.200, 0.100, 0.050), (200.0, 350.0), flat=True),
    ObjectKind("sugar", "box", (0.175, 0.090, 0.040), (250.0, 450.0), flat=True),
    ObjectKind("crackers", "box", (0.210, 0.160, 0.060), (150.0, 250.0), flat=True),
    ObjectKind("can", "cylinder", (0.033, 0.120), (700.0, 1000.0)),
    ObjectKind("cup", "cylinder", (0.040, 0.090), (300.0, 600.0)),
    ObjectKind("jar", "cylinder", (0.045, 0.100), (600.0, 900.0)),
    ObjectKind("chips", "cylinder", (0.037, 0.200), (200.0, 350.0)),
)
"""Packages, cans and cups; `flat` ones double as overhanging planks."""

BIG = (
    ObjectKind("carton", "box", (0.300, 0.200, 0.150), (60.0, 150.0)),
    ObjectKind("parcel", "box", (0.400, 0.300, 0.200), (40.0, 100.0)),
    ObjectKind("crate", "box", (0.250, 0.250, 0.220), (60.0, 150.0)),
    ObjectKind("tray", "box", (0.350, 0.250, 0.100), (60.0, 150.0), flat=True),
    ObjectKind("shoebox", "box", (0.320, 0.200, 0.120), (60.0, 150.0), flat=True),
)
"""Big boxes of the cluttered big-box group (KIT-SR scenes 50-59)."""

WEIGHTS = tuple(kind for kind in SMALL if kind.name in ("can", "jar", "tea", "vitamins", "cup"))
"""Compact objects that hold a plank down from above in the top-down patterns."""


@dataclass(frozen=True)
class ObjectDraw:
    """One concrete object: shape, size, mass, friction."""

    kind: str
    shape: str
    size_m: tuple[float, ...]
    mass_kg: float
    friction: float

    @property
    def height_m(self) -> float:
        return self.size_m[2] if self.shape == "box" else self.size_m[1]

    @property
    def half_extents_xy_m(self) -> tuple[float, float]:
        """Half extents along the object's own x and y (radius twice for a cylinder)."""
        if self.shape == "box":
            return self.size_m[0] / 2.0, self.size_m[1] / 2.0
        return self.size_m[0], self.size_m[0]

    @property
    def volume_m3(self) -> float:
        if self.shape == "box":
            return float(np.prod(self.size_m))
        return float(np.pi * self.size_m[0] ** 2 * self.size_m[1])


def draw_object(rng: np.random.Generator, kind: ObjectKind, standing: bool = False) -> ObjectDraw:
    """A concrete object of `kind`; boxes lie on their largest face unless `standing`, which
    puts a box on its side face (tall), as packages stand on a shelf."""
    size = np.asarray(kind.size_m) * rng.uniform(0.85, 1.15, size=len(kind.size_m))
    if kind.shape == "box" and standing:
        size = size[[0, 2, 1]]
    draw_size = tuple(round(float(s), 4) for s in size)
    density = rng.uniform(*kind.density_kg_m3)
    draw = ObjectDraw(kind.name, kind.shape, draw_size, 0.0, round(float(rng.uniform(0.5, 0.9)), 2))
    mass = float(np.clip(density * draw.volume_m3, 0.02, 3.0))
    return ObjectDraw(kind.name, kind.shape, draw_size, round(mass, 3), draw.friction)
