"""SPA's centre-of-mass check (`SupportParameters.centre_of_mass_margin_m`, a named deviation
from thesis Algorithm 2): top-down edges only for objects that do not stand by themselves."""

import numpy as np
import pytest
from shapely.geometry import LineString, Polygon, box

from perception.parameters import SupportParameters
from perception.primitives import Box, Cylinder
from perception.support import ExtractionStrategy, extract_support
from perception.support.polygon import holds_from_above, stands_by_itself
from tests.perception.test_support_scenes import ALL_SCENES, overhang_scene, placed, scene, top_of

A10N_SPA = ExtractionStrategy.from_name("a10n+spa")
AS_PRINTED = SupportParameters(centre_of_mass_margin_m=None)


def _top_down(built, params: SupportParameters) -> set[tuple[str, str]]:
    graph = extract_support(built, A10N_SPA, params)
    return {(e.supporter, e.supported) for e in graph.edges if str(e.kind) == "top-down"}


def _package_on_smaller_box(offset_x_m: float, yaw: float = 0.0):
    """A 30 x 16 cm package P on a 10 x 10 cm box S (r_s <= 0.21), a can W on P over S."""
    support = placed("S", Box((0.10, 0.10, 0.10)), 0.6, 0.0)
    package = placed("P", Box((0.30, 0.16, 0.04)), 0.6 + offset_x_m, 0.0, top_of(support), yaw)
    weight = placed("W", Cylinder(0.03, 0.08), 0.6, 0.0, top_of(package))
    return scene(support, package, weight)


def test_centred_package_stands_by_itself() -> None:
    built = _package_on_smaller_box(0.02)  # r_s = 0.21, centre 3 cm inside S
    assert _top_down(built, AS_PRINTED) == {("W", "P")}  # the thesis's r_s test alone
    assert _top_down(built, SupportParameters()) == set()
    assert _top_down(built, SupportParameters(centre_of_mass_margin_m=0.05)) == {("W", "P")}


def test_overhanging_package_keeps_its_top_down_edge() -> None:  # Fig. 3.7b
    assert _top_down(overhang_scene(), SupportParameters()) == {("B", "A")}
    assert _top_down(_package_on_smaller_box(0.07), SupportParameters()) == {("W", "P")}


@pytest.mark.parametrize("seed", range(12))
def test_check_only_removes_edges_and_grows_with_the_margin(seed: int) -> None:
    rng = np.random.default_rng(seed)
    built = _package_on_smaller_box(float(rng.uniform(-0.12, 0.12)), float(rng.uniform(-0.4, 0.4)))
    printed = _top_down(built, AS_PRINTED)
    margins = sorted(rng.uniform(0.0, 0.06, 3))
    found = [_top_down(built, SupportParameters(centre_of_mass_margin_m=m)) for m in margins]
    assert found[0] <= found[1] <= found[2] <= printed
    # P stands by itself exactly when its centre is over S (margin 0).
    centre_over_s = abs(built.objects[1].pose.position_m[0] - 0.6) < 0.05
    assert (("W", "P") in _top_down(built, SupportParameters())) == (not centre_over_s)


@pytest.mark.parametrize("name", sorted(ALL_SCENES))
def test_check_changes_nothing_where_r_s_is_large(name: str) -> None:
    built = ALL_SCENES[name]()
    assert _top_down(built, SupportParameters()) <= _top_down(built, AS_PRINTED)
    if name != "overhang":
        assert _top_down(built, AS_PRINTED) == set()


def test_stands_by_itself_needs_the_margin_and_an_area() -> None:
    square = box(0.0, 0.0, 0.1, 0.1)
    polygons = np.array([square, square, square, Polygon(), LineString([(0, 0), (0.1, 0)])],
                        dtype=object)
    centres = np.array([[0.05, 0.05], [0.095, 0.05], [0.2, 0.05], [0.0, 0.0], [0.05, 0.0]])
    np.testing.assert_array_equal(stands_by_itself(polygons, centres, 0.01),
                                  [True, False, False, False, False])
    np.testing.assert_array_equal(stands_by_itself(polygons, centres, 0.0),
                                  [True, True, False, False, False])



def _plank_with_two_objects_on_it(second_x_m: float):
    """A 30 cm plank P overhanging a 10 cm box S by 18 cm towards +x (it tips without help),
    a can W on its supported end and a second can V at `second_x_m`."""
    support = placed("S", Box((0.10, 0.10, 0.10)), 0.6, 0.0)
    plank = placed("P", Box((0.30, 0.10, 0.03)), 0.68, 0.0, top_of(support))
    weight = placed("W", Cylinder(0.025, 0.06), 0.56, 0.0, top_of(plank))
    other = placed("V", Cylinder(0.025, 0.06), second_x_m, 0.0, top_of(plank))
    return scene(support, plank, weight, other)


ALL_HOLDERS = SupportParameters(holders_beyond_tipping_line=False)


def test_only_loads_beyond_the_tipping_line_hold_from_above() -> None:
    overhanging = _plank_with_two_objects_on_it(0.77)  # V on the overhang: it only tips P
    assert _top_down(overhanging, SupportParameters()) == {("W", "P")}
    assert _top_down(overhanging, ALL_HOLDERS) == {("W", "P"), ("V", "P")}
    both_held = _plank_with_two_objects_on_it(0.59)  # V over S too
    assert _top_down(both_held, SupportParameters()) == {("W", "P"), ("V", "P")}


def test_when_no_load_can_hold_every_object_on_it_keeps_its_edge() -> None:
    support = placed("S", Box((0.10, 0.10, 0.10)), 0.6, 0.0)
    plank = placed("P", Box((0.30, 0.10, 0.03)), 0.68, 0.0, top_of(support))
    tip = placed("V", Cylinder(0.025, 0.06), 0.77, 0.0, top_of(plank))
    built = scene(support, plank, tip)  # cannot be at rest: the geometry is off somewhere
    assert _top_down(built, SupportParameters()) == {("V", "P")}


@pytest.mark.parametrize("seed", range(10))
def test_holders_are_those_on_the_far_side_of_the_tipping_line(seed: int) -> None:
    rng = np.random.default_rng(seed)
    square = box(0.0, 0.0, 0.1, 0.1)
    centre = np.array([0.1 + rng.uniform(0.01, 0.2), rng.uniform(0.0, 0.1)])  # beyond x = 0.1
    load = rng.uniform(-0.1, 0.4, 2)
    assert holds_from_above(square, centre, load) == (load[0] < 0.1)
    assert holds_from_above(square, centre, rng.uniform(0.0, 0.1, 2))  # over the support
    assert holds_from_above(Polygon(), centre, load)  # no supporter: no tipping line
