"""A renderer handed out again draws what a new one would."""

import mujoco
import numpy as np

from robot.depth_camera import NamedCamera, render_depth
from robot.renderers import MAX_KEPT, close_kept_renderers, shared_renderer
from robot.world import OVERVIEW_CAMERA, build_world
from tests.robot.test_depth_camera import box_scene


def fresh_rgb(model: mujoco.MjModel, data: mujoco.MjData) -> np.ndarray:
    with mujoco.Renderer(model, height=120, width=160) as renderer:
        renderer.update_scene(data, camera=OVERVIEW_CAMERA)
        return renderer.render().copy()


def test_reused_renderer_is_the_same_object_and_draws_as_a_new_one() -> None:
    world = build_world(box_scene())
    data = world.new_data()
    first = shared_renderer(world.model, 120, 160)
    # leave it as a film or a depth look would: shadows off, segmentation on
    first.scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = 0
    first.enable_segmentation_rendering()
    again = shared_renderer(world.model, 120, 160)
    assert again is first
    again.update_scene(data, camera=OVERVIEW_CAMERA)
    np.testing.assert_array_equal(again.render(), fresh_rgb(world.model, data))


def test_depth_looks_repeat_exactly() -> None:
    world = build_world(box_scene())
    data = world.new_data()
    view = NamedCamera(OVERVIEW_CAMERA)
    one, two = (render_depth(world, data, view, 160, 120) for _ in range(2))
    np.testing.assert_array_equal(one.depth_m, two.depth_m)
    np.testing.assert_array_equal(one.labels, two.labels)
    np.testing.assert_array_equal(one.colour, two.colour)


def test_other_models_and_sizes_get_their_own_and_old_ones_are_dropped() -> None:
    worlds = [build_world(box_scene()) for _ in range(MAX_KEPT + 1)]
    renderers = [shared_renderer(w.model, 60, 80) for w in worlds]
    assert len({id(r) for r in renderers}) == len(worlds)
    assert shared_renderer(worlds[-1].model, 60, 80) is renderers[-1]
    assert shared_renderer(worlds[-1].model, 30, 40) is not renderers[-1]
    assert shared_renderer(worlds[0].model, 60, 80) is not renderers[0]  # closed, made anew


def test_closing_the_kept_renderers_frees_them_for_a_next_run() -> None:
    world = build_world(box_scene())
    first = shared_renderer(world.model, 60, 80)
    assert close_kept_renderers() >= 1
    assert close_kept_renderers() == 0
    again = shared_renderer(world.model, 60, 80)
    assert again is not first
    again.update_scene(world.new_data(), camera=OVERVIEW_CAMERA)
    assert again.render().any()
