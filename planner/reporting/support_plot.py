"""Drawing a support graph the way thesis Fig. 3.5 does (black act, blue unknown, red top-down)."""

from pathlib import Path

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
    import networkx as nx

    figure, axes = plt.subplots(figsize=(7, 5.5), dpi=110)
    drawn = graph.to_networkx()
    nx.draw_networkx_nodes(drawn, positions, ax=axes, node_size=700, edgecolors="black",
                           node_color=[colours[name] for name in drawn.nodes])
    label_at = {name: (x, y - 0.03) for name, (x, y) in positions.items()}
    nx.draw_networkx_labels(drawn, label_at, ax=axes, font_size=9, verticalalignment="top")
    for edge in graph.edges:
        # both directions between two objects: bend the arrows apart
        bend = 0.25 if drawn.has_edge(edge.supported, edge.supporter) else 0.0
        style = {"connectionstyle": f"arc3,rad={bend}", "edge_color": KIND_COLOURS[edge.kind]}
        pair = [(edge.supporter, edge.supported)]
        nx.draw_networkx_edges(drawn, positions, edgelist=pair, ax=axes, arrows=True,
                               arrowstyle="-|>", width=1.6, node_size=700,
                               style="-" if edge.direct else "--", **style)
        label = {pair[0]: f"{edge.probability:.2f}"}
        nx.draw_networkx_edge_labels(drawn, positions, edge_labels=label, ax=axes, font_size=8,
                                     font_color=KIND_COLOURS[edge.kind], bbox={"alpha": 0},
                                     rotate=False, horizontalalignment="left", label_pos=0.4,
                                     connectionstyle=style["connectionstyle"])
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
