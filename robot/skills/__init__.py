"""Robot skills executed in a MuJoCo world with the robot in it.

| module | skill |
|---|---|
| `push` | push along d to an endpoint e (thesis §5.2.3), or by a displacement |
| `grasp` | grasp (top / side, from the primitive), lift and hold |
| `secure` | CalculateSecurePose: a hand under a potentially falling object's overhang |
| `retreat` | hands out of the scene, back to the start posture |
| `bimanual` | Algorithm 5: lift with one hand, secure with the other, detect a fall |
| `motion` | shared IK paths, joint tracking and clearance checks |
"""

from robot.skills.bimanual import (
    BimanualOptions,
    BimanualOutcome,
    BimanualPlan,
    BimanualStatus,
    choose_hands,
    execute_bimanual,
    plan_bimanual,
)
from robot.skills.grasp import GraspOutcome, GraspPlan, GraspStatus, execute_grasp, plan_grasp
from robot.skills.grasp_poses import GraspCandidate, GraspKind, GraspOptions
from robot.skills.push import (
    PushOptions,
    PushOutcome,
    PushPlan,
    PushStatus,
    plan_push,
    plan_push_by,
)
from robot.skills.push_execution import execute_push, execute_push_by
from robot.skills.retreat import RetreatOptions, RetreatOutcome, RetreatStatus, execute_retreat
from robot.skills.secure import (
    SecureOptions,
    SecureOutcome,
    SecurePlan,
    SecurePose,
    SecureStatus,
    execute_secure,
    overhang_polygon,
    plan_secure,
    secure_pose_candidates,
)

__all__ = [
    "BimanualOptions", "BimanualOutcome", "BimanualPlan", "BimanualStatus",
    "GraspCandidate", "GraspKind", "GraspOptions", "GraspOutcome", "GraspPlan", "GraspStatus",
    "PushOptions", "PushOutcome", "PushPlan", "PushStatus",
    "RetreatOptions", "RetreatOutcome", "RetreatStatus",
    "SecureOptions", "SecureOutcome", "SecurePlan", "SecurePose", "SecureStatus",
    "choose_hands", "execute_bimanual", "execute_grasp", "execute_push", "execute_push_by",
    "execute_retreat", "execute_secure", "overhang_polygon", "plan_bimanual", "plan_grasp",
    "plan_push", "plan_push_by", "plan_secure", "secure_pose_candidates",
]
