"""The scenario file's schema (docs/DESIGN.md §3), as pydantic models: shapes and types only.

Checks that need more than one field (sizes per shape, overlaps, goals) live in
`planner.scenario`, where they can name the file, the key path and the fix.
"""

from typing import Annotated, Literal

from pydantic import BaseModel, ConfigDict, Field

PositiveFloat = Annotated[float, Field(gt=0)]
UnitFloat = Annotated[float, Field(ge=0, le=1)]


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True, frozen=True)


class TableFile(_Strict):
    size: Annotated[list[PositiveFloat], Field(min_length=3, max_length=3)] = [1.2, 1.6, 0.04]
    """Full extents along world x and y, and the top's thickness (m)."""
    top_z: PositiveFloat = 0.85
    pos: Annotated[list[float], Field(min_length=2, max_length=2)] = [0.75, 0.0]


class ObjectFile(_Strict):
    name: Annotated[str, Field(pattern=r"^[A-Za-z][A-Za-z0-9_-]*$")]
    shape: Literal["box", "cylinder", "sphere"]
    size: Annotated[list[float], Field(min_length=1, max_length=3)]
    pos: Annotated[list[float], Field(min_length=2, max_length=3)]
    yaw: float | None = None
    quat: Annotated[list[float], Field(min_length=4, max_length=4)] | None = None
    mass: PositiveFloat
    friction: PositiveFloat | None = None
    com_offset: Annotated[list[float], Field(min_length=3, max_length=3)] = [0.0, 0.0, 0.0]
    color: Annotated[list[UnitFloat], Field(min_length=3, max_length=4)] | None = None


class CameraFile(_Strict):
    eye: Annotated[list[float], Field(min_length=3, max_length=3)]
    target: Annotated[list[float], Field(min_length=3, max_length=3)]
    fovy: Annotated[float, Field(gt=0, lt=180)] = 45.0


class PerceptionFile(_Strict):
    mode: Literal["camera", "ground_truth"] = "camera"
    noise: Literal["none", "kinect"] = "kinect"
    support_samples: Annotated[int, Field(ge=1)] = 100
    camera: CameraFile | None = None
    """A free depth-camera pose; without it the head-like default view is used."""


class TaskFile(_Strict):
    domain: str | None = None
    """Default: robot-actions for clear_table, else push-planning."""
    goal: str | None = None
    problem: str | None = None
    clear_table: bool = False
    """Take every object off the table in the safe order (thesis §5.1.1)."""


class PlannerFile(_Strict):
    samples_per_action: Annotated[int, Field(ge=1)] = 256
    max_replans: Annotated[int, Field(ge=0)] = 3


class ScenarioFile(_Strict):
    name: str
    robot: Literal["armar6", "armar3"] = "armar6"
    seed: Annotated[int, Field(ge=0)] = 0
    table: TableFile = TableFile()
    objects: Annotated[list[ObjectFile], Field(min_length=1)]
    perception: PerceptionFile = PerceptionFile()
    task: TaskFile | None = None
    planner: PlannerFile = PlannerFile()
