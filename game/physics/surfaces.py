"""How each road surface drives: tyre grip, how far the heading may turn, brakes, rolling drag
and the boost pads' push.

The factors scale the car's own tunables (CarParams), so the car keeps one set of numbers and
asphalt is exactly the car as tuned (every factor 1, nothing added). They live here, not in
CarParams, so ghost files (which store CarParams) keep their format. Physics takes a segment's
surface as it is, with no blending at the joints: the look blends, the tyres do not.
"""

from __future__ import annotations

from dataclasses import dataclass

from gforce.track.model import DEFAULT_SURFACE, SURFACES


@dataclass(frozen=True)
class Surface:
    name: str
    grip: float = 1.0  # × CarParams.grip: sideways speed the tyres take out per second
    turn: float = 1.0  # × the heading's turn limit (above grip: the tail steps out, it slides)
    brake: float = 1.0  # × CarParams.brake
    slide_drag: float = 1.0  # × CarParams.slide_drag: speed a slide costs
    rolling: float = 0.0  # m/s² of resistance added to CarParams.rolling (loose ground)
    push: float = 0.0  # m/s² forward, fading to 0 at CarParams.boost_top_speed (boost pads)

    @property
    def plain(self) -> bool:
        """True when it drives exactly as the car is tuned (asphalt)."""
        return self == Surface(self.name)


BY_NAME: dict[str, Surface] = {s.name: s for s in (
    Surface("asphalt"),
    Surface("concrete", grip=0.95, brake=0.95),
    # Loose: the tyres hold about half as well and the heading turns further than the car
    # goes, so it drifts; the gravel drags.
    Surface("dirt", grip=0.5, turn=0.75, brake=0.6, slide_drag=0.5, rolling=1.5),
    # Barely any grip: a turn is mostly a slide, and braking takes four times the road.
    Surface("ice", grip=0.12, turn=0.35, brake=0.25, slide_drag=0.2, rolling=-0.2),
    Surface("boost", push=28.0),
)}  # fmt: skip
assert tuple(BY_NAME) == SURFACES, "every surface of the track model drives"
ASPHALT = BY_NAME[DEFAULT_SURFACE]


def surface(name: str) -> Surface:
    """The surface called `name` (the track model only holds names from SURFACES)."""
    return BY_NAME[name]
