"""`stacktamp eval bag`: bag prediction errors, thesis Figs. 4.14-4.16 analogues.

Single step (h = 1): one-stage (PPM) vs two-stage (APM ⊙ PPM) mean position error on
the train, val and test splits and, on the test split, by bag stiffness. Long horizon:
the error at each of 60 steps from frame 0 of every test trajectory, per action, for the
recursive one-stage and two-stage models and the mixed-horizon chain. `--json` prints
`{"single_step": {"one_stage": m, "two_stage": m}, "t60": {"<action>": {"one_stage": m,
"two_stage": m, "mixed": m}}}` (test-split means in metres); PNG plots go to `--plots`.
"""

import argparse
import json
from pathlib import Path

from rich.table import Table as RichTable

from planner.commands.common import console, output_file, output_folder
from prediction.shipped import DEFAULT_WEIGHTS


def run(args: argparse.Namespace) -> int:
    import torch

    from prediction.bag.data import load_trajectories
    from prediction.bag.evaluation import (
        long_horizon_report,
        plot_reports,
        single_step_report,
        summary,
    )
    from prediction.bag.predictors import BagModels
    from prediction.bag.training import load_weights, weights_path

    torch.set_num_threads(args.threads)
    if args.pictures:
        from prediction.bag.pictures import render_actions

        for path in render_actions(args.pictures):
            console().print(f"picture: {path}")
        return 0
    loaded = {(kind, h): load_weights(weights_path(kind, h, args.weights))
              for kind in ("apm", "ppm") for h in (1, 5)}
    split_seed = int(loaded[("ppm", 1)][1].get("train_config", {}).get("seed", 0))
    models = BagModels(ppm={h: loaded[("ppm", h)][0] for h in (1, 5)},
                       apm={h: loaded[("apm", h)][0] for h in (1, 5)})
    trajectories = load_trajectories(args.data, split_seed)
    single = single_step_report(models, trajectories)
    long = long_horizon_report(models, [t for t in trajectories if t.split == "test"])
    result = summary(single, long)
    plots = plot_reports(single, long, args.plots) if args.plots else []
    if args.report:
        args.report.parent.mkdir(parents=True, exist_ok=True)
        args.report.write_text(json.dumps({"summary": result, "single_step": single,
                                           "long_horizon": long}, indent=1) + "\n")
    if args.json:
        print(json.dumps(result))
        return 0
    out = console()
    table = RichTable(title="single step (h = 1): mean position error [cm]", title_justify="left")
    for column in ("group", "one-stage", "two-stage", "no motion", "pairs"):
        table.add_column(column, justify="left" if column == "group" else "right")
    for key in ("by_split", "by_stiffness"):
        for group, values in single[key].items():
            name = group if key == "by_split" else f"test, {group}"
            table.add_row(name, *(f"{100 * values[s]['mean_m']:.3f}"
                                  for s in ("one_stage", "two_stage", "no_motion")),
                          str(values["one_stage"]["pairs"]))
    out.print(table)
    table = RichTable(title="test split, t = 60: mean position error [cm]", title_justify="left")
    for column in ("action", "one-stage", "two-stage", "mixed", "no motion", "trajectories"):
        table.add_column(column, justify="left" if column == "action" else "right")
    for action, values in long.items():
        table.add_row(action, *(f"{100 * values[s]['mean_m'][-1]:.2f}"
                                for s in ("one_stage", "two_stage", "mixed", "no_motion")),
                      str(values["mixed"]["trajectories"]))
    out.print(table)
    for path in plots:
        out.print(f"plot: {path}")
    return 0


def register_eval(kinds: argparse._SubParsersAction) -> None:
    parser = kinds.add_parser(
        "bag", help="bag prediction: one- vs two-stage, mixed horizon (thesis Figs. 4.14-4.16)",
        description=__doc__.split("\n\n", 1)[1],
    )
    parser.add_argument("--data", type=Path, default=Path("data/bag"), metavar="DIR",
                        help="the `stacktamp datagen bag` folder the models were trained on "
                        "(default data/bag)")
    parser.add_argument("--weights", type=Path, default=DEFAULT_WEIGHTS.parent, metavar="DIR",
                        help="folder with bag_{apm,ppm}_h{1,5}.pt (default prediction/weights)")
    parser.add_argument("--plots", type=output_folder, default="docs/images", metavar="DIR",
                        help="where to write bag_single_step.png and bag_long_horizon.png "
                        "(default docs/images)")
    parser.add_argument("--report", type=output_file, default=None, metavar="PATH",
                        help="also write every number (per split, stiffness, step) as JSON")
    parser.add_argument("--threads", type=int, default=1, metavar="N",
                        help="torch CPU threads (default 1)")
    parser.add_argument("--pictures", type=output_folder, default=None, metavar="DIR",
                        help="only render one trajectory of each action (seed 0, as datagen "
                        "makes it) as DIR/bag_<action>.png and exit (needs MUJOCO_GL=egl)")
    parser.add_argument("--json", action="store_true", help="print the summary JSON only")
    parser.set_defaults(func=run)
