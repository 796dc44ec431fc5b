"""`stacktamp support` on shipped scenarios."""

import json
from pathlib import Path

import pytest

from planner.cli import main
from planner.scenario.loading import SCENARIOS_DIR


def support_json(capsys: pytest.CaptureFixture, *args: str) -> dict:
    assert main(["support", *args, "--json"]) == 0
    return json.loads(capsys.readouterr().out)


def test_prob_finds_top_down_support_of_the_filters(capsys: pytest.CaptureFixture) -> None:
    document = support_json(capsys, str(SCENARIOS_DIR / "coffee-filters-top-down.yaml"))
    edges = {(e["supporter"], e["supported"]): e for e in document["support"]}
    assert edges[("coffee_filters", "container")]["kind"] == "top-down"
    assert edges[("coffee_filters", "container")]["p"] > 0.5
    assert edges[("container", "coffee_filters")]["p"] > 0.5


def test_a10n_on_free_standing_objects_gives_table_edges_only(
    capsys: pytest.CaptureFixture,
) -> None:
    document = support_json(capsys, str(SCENARIOS_DIR / "default.yaml"), "--strategy", "a10n")
    assert {(e["supporter"], e["supported"]) for e in document["support"]} == {
        ("table", "large_box"), ("table", "small_box"), ("table", "sponge")}


def test_same_seed_same_probabilities(capsys: pytest.CaptureFixture) -> None:
    path = str(SCENARIOS_DIR / "chips-can.yaml")
    assert support_json(capsys, path, "--samples", "20") == support_json(
        capsys, path, "--samples", "20")


def test_graph_picture(tmp_path: Path) -> None:
    output = tmp_path / "graph.png"
    assert main(["support", str(SCENARIOS_DIR / "chips-can.yaml"), "--samples", "10",
                 "-o", str(output)]) == 0
    assert output.read_bytes()[:4] == b"\x89PNG"


def test_bad_samples_exit_2(capsys: pytest.CaptureFixture) -> None:
    with pytest.raises(SystemExit) as stopped:  # argparse: usage and the option's message
        main(["support", str(SCENARIOS_DIR / "default.yaml"), "--samples", "0"])
    assert stopped.value.code == 2
    assert "argument --samples: expected an integer >= 1, found 0" in capsys.readouterr().err



def test_a_second_view_is_taken_where_support_is_in_doubt(capsys: pytest.CaptureFixture) -> None:
    scenario = SCENARIOS_DIR / "experiments" / "hidden-supporters.yaml"
    one = support_json(capsys, str(scenario), "--perceive")
    assert main(["support", str(scenario), "--perceive", "--views", "2", "--json"]) == 0
    captured = capsys.readouterr()
    two, notes = json.loads(captured.out), captured.err
    assert not {"hidden", "pillar"} & set(one["objects"])
    assert {"hidden", "pillar"} & set(two["objects"])
    assert "in doubt: plank" in notes and "second look (" in notes and "edge " in notes
    assert main(["support", str(scenario), "--views", "2"]) == 2  # needs --perceive
    assert "--views 2 needs --perceive" in capsys.readouterr().err
