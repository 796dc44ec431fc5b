"""The closed loop of `stacktamp run`: the executive, the robot's body and the simulated world,
perception in the loop, execution of each action, run records and the scorer."""
