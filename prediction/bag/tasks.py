"""The 20 bag tasks of thesis Appendix B: action × stiffness × content × handle state."""

from dataclasses import dataclass

from perception.errors import InputError

ACTIONS = ("push", "circle", "open", "lift")
"""Pushing an object towards the bag, circular handle motion, opening, lifting."""
ACTION_TITLES = {"push": "Pushing an object towards the bag",
                 "circle": "Handle motion along a circular trajectory",
                 "open": "Opening the bag", "lift": "Lifting the bag"}


@dataclass(frozen=True)
class BagTask:
    """One row of the Appendix B table."""

    task_id: int
    stiffness: str
    """"soft" or "stiff"."""
    ball_inside: bool
    left: str
    """Left handle: "fixed" or "moving"."""
    right: str
    """Right handle: "fixed" or "released"."""
    action: str

    @property
    def name(self) -> str:
        content = "inside" if self.ball_inside else "empty"
        return f"{self.task_id:02d}-{self.action}-{self.stiffness}-{content}-right-{self.right}"

    @property
    def controlled(self) -> str:
        """What the action moves: the pushed sphere or the left hand."""
        return "sphere" if self.action == "push" else "left hand"


def _rows() -> tuple[BagTask, ...]:
    # (left, right, action) per pair of rows (object inside, empty), as in Appendix B.
    pattern = [("fixed", "fixed", "push"), ("moving", "fixed", "circle"),
               ("moving", "released", "circle"), ("moving", "fixed", "open"),
               ("moving", "released", "lift")]
    tasks = []
    for stiffness in ("soft", "stiff"):
        for left, right, action in pattern:
            for inside in (True, False):
                tasks.append(BagTask(len(tasks) + 1, stiffness, inside, left, right, action))
    return tuple(tasks)


TASKS: tuple[BagTask, ...] = _rows()
TASK_BY_ID = {task.task_id: task for task in TASKS}


def parse_tasks(text: str) -> tuple[BagTask, ...]:
    """Tasks from "all", "1-20", "3,5,9", an action name ("lift") or a task name."""
    text = text.strip()
    if text == "all":
        return TASKS
    chosen: list[BagTask] = []
    for part in text.split(","):
        part = part.strip()
        if part in ACTIONS:
            chosen += [t for t in TASKS if t.action == part]
            continue
        by_name = [t for t in TASKS if t.name == part]
        if by_name:
            chosen += by_name
            continue
        low, _, high = part.partition("-")
        try:
            ids = range(int(low), int(high or low) + 1)
        except ValueError:
            raise InputError(
                f"--tasks: unknown task {part!r}; expected 'all', task ids 1-20 ('3', '1-4', "
                f"'2,7'), an action {list(ACTIONS)} or a task name such as "
                f"{TASKS[0].name!r}") from None
        for task_id in ids:
            if task_id not in TASK_BY_ID:
                raise InputError(f"--tasks: no task {task_id}; tasks are 1-{len(TASKS)}")
            chosen.append(TASK_BY_ID[task_id])
    unique = {t.task_id: t for t in chosen}
    return tuple(unique[i] for i in sorted(unique))
