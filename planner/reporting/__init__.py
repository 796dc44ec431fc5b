"""What a run shows: the report (HTML, JSON), its pictures and videos, support-graph and yaw-profile
plots."""
