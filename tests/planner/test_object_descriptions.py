"""Loading notes the objects the camera cannot tell apart, and the colours it gave."""

from pathlib import Path

import yaml

from planner.scenario.loading import load_scenario
from planner.scenario.object_descriptions import identity_notes

ONE_PUSH = Path(__file__).parent / "scenarios" / "one-push.yaml"


def test_look_alikes_are_named_and_default_colours_listed(tmp_path):
    data = yaml.safe_load(ONE_PUSH.read_text())
    data["objects"][1]["size"] = list(data["objects"][0]["size"])
    data["objects"][0]["color"] = [0.8, 0.12, 0.1]
    data["objects"][1]["color"] = [0.8, 0.12, 0.1]
    path = tmp_path / "twins.yaml"
    path.write_text(yaml.safe_dump(data))
    notes = identity_notes(load_scenario(path))
    assert any("box and cup look alike" in note for note in notes)

    data["objects"][1].pop("color")
    path.write_text(yaml.safe_dump(data))
    scenario = load_scenario(path)
    assert scenario.default_coloured == ("cup",)
    box, cup = scenario.scene.objects
    assert cup.rgba[:3] != box.rgba[:3]
    assert any("no colour given for cup" in note for note in identity_notes(scenario))
