"""Watching a simulation advance: callables told after every control period of one
`MjData` (`robot.skills.motion`, `robot.settle`), e.g. to film what the robot does.

An observer belongs to one `MjData`: other simulations (the robot's own model of the
scene, dry runs on other threads, worlds MuJoCo builds while compiling) never call it.
"""

from collections.abc import Callable, Iterator
from contextlib import contextmanager

import mujoco

__all__ = ["notify", "observing"]

_OBSERVERS: dict[int, Callable[[mujoco.MjData], None]] = {}


@contextmanager
def observing(data: mujoco.MjData, observer: Callable[[mujoco.MjData], None]) -> Iterator[None]:
    """`observer(data)` runs after each control period of `data` inside the block."""
    key = id(data)
    previous = _OBSERVERS.get(key)
    _OBSERVERS[key] = observer
    try:
        yield
    finally:
        if previous is None:
            _OBSERVERS.pop(key, None)
        else:
            _OBSERVERS[key] = previous


def notify(data: mujoco.MjData) -> None:
    """Tells `data`'s observer, if it has one, that `data` advanced."""
    observer = _OBSERVERS.get(id(data))
    if observer is not None:
        observer(data)
