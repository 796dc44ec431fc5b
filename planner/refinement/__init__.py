"""From a symbolic plan to pushes and lifts: sampling, effect models, candidate judging, strokes,
backtracking, bans and learned obstructions (thesis Algorithm 6)."""
