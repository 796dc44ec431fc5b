"""Evaluation strategies of the deterministic extraction (thesis §3.4.1: α0, α10N, α10S, ±SPA)."""

from dataclasses import dataclass
from enum import StrEnum

from perception.errors import InputError
from perception.parameters import SupportParameters


class VerticalPlanePolicy(StrEnum):
    """What a near-vertical separating plane between two touching objects means."""

    ALPHA0 = "a0"
    """No threshold (α_max = 0): the plane's tilt always decides who acts on whom."""
    ALPHA10N = "a10n"
    """Planes within α_max of vertical: assume no support."""
    ALPHA10S = "a10s"
    """Planes within α_max of vertical: assume support both ways (kind `unknown`)."""


@dataclass(frozen=True)
class ExtractionStrategy:
    """A vertical-plane policy, optionally followed by support polygon analysis (Alg. 2)."""

    vertical: VerticalPlanePolicy = VerticalPlanePolicy.ALPHA10N
    support_polygon: bool = True
    """Add top-down edges where an object's support area ratio is below r_s,min."""

    @classmethod
    def from_name(cls, name: str) -> "ExtractionStrategy":
        """Parses the CLI's names: `a0`, `a10n`, `a10s`, each optionally with `+spa`."""
        base, plus, suffix = name.strip().lower().partition("+")
        valid = [policy.value for policy in VerticalPlanePolicy]
        if base not in valid or (plus and suffix != "spa"):
            options = valid + [f"{v}+spa" for v in valid]
            raise InputError(f"unknown support strategy {name!r}; valid strategies: {options}")
        return cls(VerticalPlanePolicy(base), support_polygon=bool(plus))

    @property
    def name(self) -> str:
        return self.vertical.value + ("+spa" if self.support_polygon else "")

    def vertical_angle_max_rad(self, params: SupportParameters) -> float:
        """α_max under this strategy: 0 for α0, the parameter otherwise."""
        if self.vertical is VerticalPlanePolicy.ALPHA0:
            return 0.0
        return params.vertical_plane_angle_max_rad


DEFAULT_STRATEGY = ExtractionStrategy()
"""α10N+SPA: the thesis's best compromise (§3.4.1), also used inside the Monte-Carlo estimate."""
