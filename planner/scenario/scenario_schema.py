"""The scenario file's schema (docs/DESIGN.md §3), as pydantic models: shapes and types only.

Checks that need more than one field (sizes per shape, overlaps, goals) live in
`planner.scenario.loading`, where they can name the file, the key path and the fix.
"""

from typing import Annotated, Literal

from pydantic import BaseModel, ConfigDict, Field

from perception.limits import FRICTION, MASS_KG, MAX_COORDINATE_M

# The bounds of docs/DESIGN.md §3: generous for a table-top scene, tight enough that no
# value reaches MuJoCo that it cannot build or simulate sensibly.
MAX_SEED = 2**32 - 1
"""numpy, torch and MuJoCo all take a seed this large."""
TABLE_EXTENT_M = (0.3, 5.0)
TABLE_THICKNESS_M = (0.005, 0.3)
TABLE_TOP_Z_M = (0.1, 2.0)
MIN_LEG_M = 0.05
"""The legs under the top (top_z - thickness) are at least this long."""
MAX_YAW_RAD = 6.2832
"""One turn either way: a larger yaw is most likely degrees."""
MAX_HEIGHT_ABOVE_TABLE_M = 2.0
MAX_CAMERA_DISTANCE_M = 20.0
MAX_SAMPLES = 100_000
MAX_REPLANS = 100


def _between(bounds: tuple[float, float]) -> object:
    return Annotated[float, Field(ge=bounds[0], le=bounds[1])]


PositiveFloat = Annotated[float, Field(gt=0)]
UnitFloat = Annotated[float, Field(ge=0, le=1)]
Coordinate = Annotated[float, Field(ge=-MAX_COORDINATE_M, le=MAX_COORDINATE_M)]
CameraCoordinate = Annotated[float, Field(ge=-MAX_CAMERA_DISTANCE_M, le=MAX_CAMERA_DISTANCE_M)]


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True, frozen=True, allow_inf_nan=False)


class TableFile(_Strict):
    size: Annotated[list[PositiveFloat], Field(min_length=3, max_length=3)] = [1.2, 1.6, 0.04]
    """Full extents along world x and y, and the top's thickness (m); bounds checked in
    `planner.scenario.loading` (per entry, with the legs' length)."""
    top_z: _between(TABLE_TOP_Z_M) = 0.85
    pos: Annotated[list[Coordinate], Field(min_length=2, max_length=2)] = [0.75, 0.0]


class ObjectFile(_Strict):
    name: Annotated[str, Field(pattern=r"^[A-Za-z][A-Za-z0-9_-]*$")]
    shape: Literal["box", "cylinder", "sphere"]
    size: Annotated[list[float], Field(min_length=1, max_length=3)]
    """Bounds checked in `planner.scenario.loading`, where the shape says what each entry means."""
    pos: Annotated[list[Coordinate], Field(min_length=2, max_length=3)]
    yaw: Annotated[float, Field(ge=-MAX_YAW_RAD, le=MAX_YAW_RAD)] | None = None
    quat: Annotated[list[Annotated[float, Field(ge=-1.01, le=1.01)]],
                    Field(min_length=4, max_length=4)] | None = None
    mass: _between(MASS_KG)
    friction: _between(FRICTION) | None = None
    com_offset: Annotated[list[float], Field(min_length=3, max_length=3)] = [0.0, 0.0, 0.0]
    """In the object frame; checked to lie inside the object's bounding box."""
    color: Annotated[list[UnitFloat], Field(min_length=3, max_length=4)] | None = None


class CameraFile(_Strict):
    eye: Annotated[list[CameraCoordinate], Field(min_length=3, max_length=3)]
    target: Annotated[list[CameraCoordinate], Field(min_length=3, max_length=3)]
    fovy: Annotated[float, Field(gt=0, lt=180)] = 45.0


class PerceptionFile(_Strict):
    mode: Literal["camera", "ground_truth"] = "camera"
    noise: Literal["none", "kinect"] = "kinect"
    support_samples: Annotated[int, Field(ge=1, le=MAX_SAMPLES)] = 100
    camera: CameraFile | None = None
    """A free depth-camera pose; without it the head-like default view is used."""


class PlaceRegionFile(_Strict):
    center: Annotated[list[Coordinate], Field(min_length=2, max_length=2)]
    size: Annotated[list[PositiveFloat], Field(min_length=2, max_length=2)]
    """Full extents along world x and y (m); checked to lie on the table."""


class TaskFile(_Strict):
    domain: str | None = None
    """Default: robot-actions for clear_table, else push-planning."""
    goal: str | None = None
    problem: str | None = None
    clear_table: bool = False
    """Take every object off the table in the safe order (thesis §5.1.1)."""
    place_regions: Annotated[list[PlaceRegionFile], Field(min_length=1, max_length=8)] | None \
        = None
    """clear_table: where the robot puts what it lifts (default: a strip at each side of
    the table, `planner.scenario.place_regions.default_place_regions`)."""


class PlannerFile(_Strict):
    samples_per_action: Annotated[int, Field(ge=1, le=MAX_SAMPLES)] = 256
    max_replans: Annotated[int, Field(ge=0, le=MAX_REPLANS)] = 3


class ScenarioFile(_Strict):
    name: str
    robot: Literal["armar6", "armar3"] = "armar6"
    seed: Annotated[int, Field(ge=0, le=MAX_SEED)] = 0
    table: TableFile = TableFile()
    objects: Annotated[list[ObjectFile], Field(min_length=1)]
    perception: PerceptionFile = PerceptionFile()
    task: TaskFile | None = None
    planner: PlannerFile = PlannerFile()
