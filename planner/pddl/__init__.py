"""PDDL on unified-planning: the domain and its ground operators, the planning task of a grounded
scene, symbolic progression and goal tests (SequentialSimulator), files, engines and solving."""
