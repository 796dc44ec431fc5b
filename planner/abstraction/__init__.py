"""From a perceived scene to symbolic facts: predicate grounding from geometry, and what the robot
believes about the goal."""
