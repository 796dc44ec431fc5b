"""Clear-table (`task.clear_table: true`, thesis §5.1.1): the executive's loop that lifts
the first object of the safe order and puts it down in a place region, until the camera
sees no object outside them.

`ClearingTable` is a part of the executive's run (`planner.execution.executive`): it uses the run's
body, perceptions, planning (`pursue`) and hidden state, and keeps the footprints of what
it put down (`put_down_footprints`), which the free spots keep clear of.
"""

from perception.scene import Scene
from planner.execution.perceiving import robot_camera
from planner.execution.run_records import PerceptionRecord, RunStatus
from planner.execution.run_records import RunStopped as _Stop
from planner.scenario.place_regions import free_spots, in_place_region, placed_footprint
from robot.skills.place import PLACE

__all__ = ["ClearingTable"]


class ClearingTable:
    """The clear-table part of the executive's run."""

    def clear_table(self, perception: PerceptionRecord) -> str:
        """Thesis §5.1.1: lift the first object of the safe order with a second hand (the
        planner chooses one hand or a secured lift), put it down in a place region, look
        again; until the camera sees no object outside the place regions."""
        regions = self.scenario.task.place_regions
        self.body.arm_preference = self.arms_with_room
        while True:
            left = {obj.name for obj in perception.scene.objects
                    if not in_place_region(obj, regions)}
            if not left:
                break
            # the robot has two hands: support from above that one can secure is no
            # reason to take the object below first (thesis §5.1.2)
            order = [name for name in perception.support.safe_order(second_hand=True)
                     if name in left]
            target = order[0]
            self.context = self.context_for(f"(lifted {target.lower()})")
            self.pursue(perception)
            # the target, and what the plan lifted off it first (a lift needs its object
            # to carry nothing), in the order they were lifted; a securing hand keeps
            # holding what it secures
            for name in list(self.body.held):
                self.put_down(name)
                pddl = name.lower()
                for hand in self.config.grounding.hands:
                    if ("supp", hand, pddl) in self.hidden.facts:
                        self.hidden = self.hidden.without("supp", hand, pddl).freeing(hand)
            # what is put down is done with: no later goal names it
            for name in self.body.placed:
                self.hidden = self.hidden.without("lifted", name.lower())
            perception = self.perceive(len(self.executions))
        return (f"the camera sees no object left outside the place regions: "
                f"{', '.join(self.body.placed)} lifted and put down in that order (the first "
                "of the safe order each time, after what rested on it)")

    def arms_with_room(self, name: str, scene: Scene, free: tuple[str, ...]
                       ) -> tuple[str, ...]:
        """Of the `free` arms, those whose side of the table has room to put `name` down
        (as it lies now), the most room first; all of them when none has."""
        room = {side: len(free_spots(scene.object(name), self.scenario.task.place_regions,
                                     scene, 1.0 if side == "left" else -1.0,
                                     self.put_down_footprints, None, PLACE.turns_rad))
                for side in free}
        with_room = tuple(sorted((side for side in free if room[side]),
                                 key=lambda side: -room[side]))
        return with_room or free

    def put_down(self, name: str) -> None:
        """Puts the held `name` down on a free spot of a place region (its hand's side
        first), from what the robot saw last."""
        scene = self.perceptions[-1].scene
        held = self.body.held_object(name)
        side = 1.0 if self.body.held[name] == "left_hand" else -1.0
        spots = free_spots(held, self.scenario.task.place_regions, scene, side,
                           self.put_down_footprints,
                           lambda points: robot_camera(self.scenario).sees(points, margin=1.0),
                           PLACE.turns_rad)
        outcome = self.body.put_down(name, spots, scene)
        if not outcome.success:
            raise _Stop(RunStatus.EXECUTION_DIVERGED, f"cannot put {name} down in a place "
                        f"region ({len(spots)} free spots tried): {outcome.reason}")
        self.put_down_footprints.append(placed_footprint(held, outcome.spot_xy_m,
                                                         outcome.turn_rad))
