"""Rendered frame sequences of the four bag actions (for docs/images)."""

from pathlib import Path

from prediction.bag.episodes import sample_episode
from prediction.bag.record import simulate_episode
from prediction.bag.tasks import ACTION_TITLES, TASK_BY_ID
from robot.bag.render import BagRenderer, save_strip

SHOWN_TASKS = {"push": 1, "circle": 3, "open": 8, "lift": 19}
"""One task per action: soft bags for push, circle and open, a stiff one lifted."""
SHOWN_FRAMES = (0, 12, 24, 36, 48, 60)


def render_actions(out_dir: Path, seed: int = 0, index: int = 0,
                   width: int = 400, height: int = 300) -> list[Path]:
    """Simulates trajectory `index` of each shown task (as `datagen bag --seed` makes it)
    and writes `bag_<action>.png` with the frames at 0, 1.2, ..., 6 s."""
    paths = []
    for action, task_id in SHOWN_TASKS.items():
        task = TASK_BY_ID[task_id]
        frames, labels, state = [], [], {}

        def on_frame(world, frame: int, frames=frames, labels=labels, state=state) -> None:
            if "renderer" not in state:
                state["renderer"] = BagRenderer(world, width, height)
            if frame in SHOWN_FRAMES:
                frames.append(state["renderer"].render())
                labels.append(f"t = {frame / 10:.1f} s")

        simulate_episode(sample_episode(seed, task, index), on_frame=on_frame)
        state["renderer"].close()
        path = out_dir / f"bag_{action}.png"
        save_strip(frames, labels, path, f"{ACTION_TITLES[action]} — task {task.name}")
        paths.append(path)
    return paths
