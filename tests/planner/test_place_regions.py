"""Place regions and free spots for putting a held object down (planner.scenario.place_regions)."""

import numpy as np
import pytest
import shapely

from perception.errors import InputError
from perception.pose import Pose
from perception.primitives import Box
from perception.rotations import quat_from_yaw
from perception.scene import Scene, SceneObject, Table
from planner.scenario.loading import load_scenario
from planner.scenario.place_regions import (
    PlaceRegion,
    default_place_regions,
    free_spots,
    in_place_region,
    placed_footprint,
)

TABLE = Table((1.2, 1.6, 0.04), 0.85, (0.75, 0.0))


def box(name, x, y, size=(0.08, 0.06, 0.06), yaw=0.0) -> SceneObject:
    return SceneObject(name, Box(size), Pose([x, y, TABLE.top_z_m + size[2] / 2],
                                             quat_from_yaw(yaw)), 0.2)


@pytest.mark.parametrize("table", [TABLE, Table((0.8, 1.2, 0.04), 0.7, (0.5, 0.1))])
def test_default_regions_lie_on_the_table_at_both_sides(table):
    regions = default_place_regions(table)
    assert len(regions) == 2
    top = table.top_polygon()
    assert all(top.contains(r.polygon()) for r in regions)
    assert sorted(np.sign(r.center_xy_m[1] - table.center_xy_m[1]) for r in regions) == [-1, 1]


def test_free_spots_keep_clear_of_objects():
    region = PlaceRegion((0.55, 0.42), (0.35, 0.25))
    scene = Scene(TABLE, (box("a", 0.50, 0.40), box("pile", 0.62, 0.0)))
    held = box("held", 0.62, 0.05, size=(0.07, 0.07, 0.07), yaw=0.3)
    spots = free_spots(held, [region], scene, preferred_y_sign=1.0, limit=50)
    assert spots
    footprints = [placed_footprint(held, (x, y), turn) for x, y, turn in spots]
    for footprint in footprints:
        assert region.polygon().contains(footprint)
        assert footprint.distance(scene.object("a").footprint()) >= 0.02 - 1e-9
    assert len(set(spots)) == len(spots)


def test_what_the_robot_put_down_stays_occupied_however_little_the_camera_sees_of_it():
    region = PlaceRegion((0.55, 0.42), (0.35, 0.25))
    held = box("held", 0.62, 0.05)
    occupied = shapely.box(0.35, 0.28, 0.75, 0.56)  # most of the region
    spots = free_spots(held, [region], Scene(TABLE, ()), occupied=[occupied])
    assert all(placed_footprint(held, (x, y), turn).distance(occupied) >= 0.02 - 1e-9
               for x, y, turn in spots)


def test_a_turned_footprint_keeps_its_area_and_centre():
    held = box("held", 0.62, 0.05, size=(0.2, 0.08, 0.03))
    placed = placed_footprint(held, (0.5, 0.4), np.pi / 2)
    assert placed.area == pytest.approx(held.footprint().area)
    assert (placed.centroid.x, placed.centroid.y) == pytest.approx((0.5, 0.4))
    minx, miny, maxx, maxy = placed.bounds
    assert maxy - miny == pytest.approx(0.2) and maxx - minx == pytest.approx(0.08)


def test_in_place_region_is_by_the_centre():
    region = PlaceRegion((0.55, 0.42), (0.35, 0.25))
    assert in_place_region(box("in", 0.55, 0.42), [region])
    assert not in_place_region(box("out", 0.55, 0.20), [region])


def test_clear_table_scenarios_refuse_place_regions_off_the_table_or_occupied(tmp_path):
    source = (load_scenario("scenarios/clear-table.yaml").source_path).read_text()
    off = source.replace("task: {clear_table: true}", "task: {clear_table: true, place_regions: "
                         "[{center: [0.5, 0.9], size: [0.2, 0.2]}]}")
    path = tmp_path / "off.yaml"
    path.write_text(off)
    with pytest.raises(InputError, match=r"place_regions.*off the\s+table"):
        load_scenario(path)
    taken = source.replace("task: {clear_table: true}", "task: {clear_table: true, "
                           "place_regions: [{center: [0.5, -0.28], size: [0.2, 0.2]}]}")
    path.write_text(taken)
    with pytest.raises(InputError, match="'can' in place region 0"):
        load_scenario(path)
    other = source.replace("task: {clear_table: true}", "task: {goal: '(lifted can)', "
                           "domain: robot-actions, place_regions: [{center: [0.5, -0.5], "
                           "size: [0.2, 0.2]}]}")
    path.write_text(other)
    with pytest.raises(InputError, match="only with clear_table"):
        load_scenario(path)


def test_spots_the_camera_sees_come_first():
    region = PlaceRegion((0.55, 0.42), (0.35, 0.25))
    held = box("held", 0.62, 0.05)
    spots = free_spots(held, [region], Scene(TABLE, ()), limit=100,
                       sees=lambda points: points[:, 0] > 0.6)  # a camera seeing far only
    seen = [x - 0.04 > 0.6 for x, _, _ in spots]  # the footprint's near edge
    assert any(seen) and not all(seen)
    assert seen == sorted(seen, reverse=True)


def test_a_long_object_is_turned_to_fit_a_narrow_region():
    region = PlaceRegion((0.55, 0.42), (0.35, 0.20))
    long = box("long", 0.62, 0.0, size=(0.09, 0.29, 0.06))  # longer than the region is wide
    assert free_spots(long, [region], Scene(TABLE, ())) == []
    spots = free_spots(long, [region], Scene(TABLE, ()), turns_rad=(0.0, np.pi / 2))
    assert spots and all(turn == pytest.approx(np.pi / 2) for _, _, turn in spots)


def test_an_arm_puts_down_on_its_own_side_only():
    regions = default_place_regions(TABLE)
    held = box("held", 0.62, 0.0)
    for side in (1.0, -1.0):
        spots = free_spots(held, regions, Scene(TABLE, ()), preferred_y_sign=side, limit=500)
        assert spots and all(np.sign(y) == side for _, y, _ in spots)
    one = [r for r in regions if r.center_xy_m[1] > 0]  # a user's single region: any arm
    assert free_spots(held, one, Scene(TABLE, ()), preferred_y_sign=-1.0)
