"""The scenario's objects in the user's words, for the robot's perception to name segments
by (`perception.identity`), and what loading notes about telling them apart."""

import warnings

from perception.identity import ObjectDescription, indistinguishable
from planner.scenario.loading import Scenario

__all__ = ["IdentityWarning", "describe_objects", "identity_notes", "warn_identity"]


class IdentityWarning(UserWarning):
    """Objects the camera can tell apart only by where they were, or given a colour."""


def describe_objects(scenario: Scenario) -> tuple[ObjectDescription, ...]:
    """Name, shape, colour and nominal size of every object (no pose, no physics)."""
    return tuple(ObjectDescription(obj.name, obj.primitive.shape, tuple(obj.rgba[:3]),
                                   tuple(float(v) for v in obj.primitive.bounding_size_m))
                 for obj in scenario.scene.objects)


def identity_notes(scenario: Scenario) -> tuple[str, ...]:
    """Look-alike objects (same colour, shape and size) and objects given a default colour."""
    notes = [f"{scenario.source_path}: {a} and {b} look alike (same colour, shape and size): "
             "the robot tells them apart by where it last saw them"
             for a, b in indistinguishable(describe_objects(scenario))]
    if scenario.default_coloured:
        coloured = {obj.name: obj.rgba[:3] for obj in scenario.scene.objects}
        notes.append(f"{scenario.source_path}: no colour given for "
                     + ", ".join(f"{name} (given {tuple(round(c, 2) for c in coloured[name])})"
                                 for name in scenario.default_coloured))
    return tuple(notes)


def warn_identity(scenario: Scenario) -> tuple[str, ...]:
    """`identity_notes`, each also issued as an `IdentityWarning`."""
    notes = identity_notes(scenario)
    for note in notes:
        warnings.warn(note, IdentityWarning, stacklevel=2)
    return notes
