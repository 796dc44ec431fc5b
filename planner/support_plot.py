"""Drawing a support graph the way thesis Fig. 3.5 does (black act, blue unknown, red top-down)."""

from pathlib import Path

import numpy as np

from perception.scene import TABLE, Scene
from perception.support_graph import SupportGraph, SupportKind

KIND_COLOURS = {
    SupportKind.ACT: "black", SupportKind.UNKNOWN: "tab:blue", SupportKind.TOP_DOWN: "tab:red",
    SupportKind.REMOVAL: "black", SupportKind.CONTACT: "dimgray",
}


def node_positions(scene: Scene) -> dict[str, tuple[float, float]]:
    """Objects drawn as the robot sees them: left (+y) on the left, higher objects higher."""
    positions = {obj.name: (-float(obj.pose.position_m[1]), float(obj.pose.position_m[2]))
                 for obj in scene.objects}
    lowest = min((z for _, z in positions.values()), default=scene.table.top_z_m)
    positions[TABLE] = (-scene.table.center_xy_m[1], lowest - 0.08)
    # Objects at nearly the same place are spread sideways so labels stay readable.
    names = sorted(positions, key=lambda n: positions[n])
    for first, second in zip(names, names[1:], strict=False):
        (x1, y1), (x2, y2) = positions[first], positions[second]
        if abs(x1 - x2) < 0.05 and abs(y1 - y2) < 0.03:
            positions[second] = (x1 + 0.06, y2)
    return positions


def draw_support_graph(graph: SupportGraph, scene: Scene, path: Path, title: str = "") -> None:
    """Writes a PNG of the graph: arrows supporter -> supported, labelled with P(SUPP)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    positions = node_positions(scene)
    colours = {obj.name: obj.rgba for obj in scene.objects} | {TABLE: (0.72, 0.58, 0.42, 1.0)}
    figure, axes = plt.subplots(figsize=(7, 5.5), dpi=110)
    pairs = {(e.supporter, e.supported) for e in graph.edges}
    for edge in graph.edges:
        start, end = np.array(positions[edge.supporter]), np.array(positions[edge.supported])
        curved = (edge.supported, edge.supporter) in pairs  # both directions: bend apart
        axes.annotate(
            "", xy=end, xytext=start,
            arrowprops={
                "arrowstyle": "-|>", "color": KIND_COLOURS[edge.kind], "lw": 1.6,
                "shrinkA": 16, "shrinkB": 16, "linestyle": "-" if edge.direct else "--",
                "connectionstyle": f"arc3,rad={0.25 if curved else 0.0}",
            },
        )
        # matplotlib's arc3 bends towards mid + rad * (dy, -dx); the arc's middle is half way.
        (dx, dy), bend = end - start, 0.25 if curved else 0.0
        middle = (start + end) / 2 + bend / 2 * np.array([dy, -dx])
        axes.text(*middle, f"{edge.probability:.2f}", fontsize=8, color=KIND_COLOURS[edge.kind],
                  ha="left", va="center")
    for name, (x, y) in positions.items():
        axes.scatter([x], [y], s=700, color=colours[name], edgecolors="black", zorder=3)
        axes.text(x, y - 0.03, name, ha="center", va="top", fontsize=9, zorder=4)
    xs, ys = zip(*positions.values(), strict=True)
    axes.set_xlim(min(xs) - 0.12, max(xs) + 0.12)
    axes.set_ylim(min(ys) - 0.08, max(ys) + 0.06)
    axes.set_axis_off()
    legend = [("act", "black", "-"), ("unknown", "tab:blue", "-"), ("top-down", "tab:red", "-"),
              ("indirect", "black", "--")]
    for label, colour, style in legend:
        axes.plot([], [], color=colour, linestyle=style, label=label)
    axes.legend(loc="upper right", fontsize=8, frameon=False)
    axes.set_title(title or "support graph: supporter → supported, P(SUPP)")
    path.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(path, bbox_inches="tight")
    plt.close(figure)
