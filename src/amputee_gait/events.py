"""Gait events (heel strike, toe off) from each foot's vertical ground reaction force.

A foot is *loaded* once its vertical GRF exceeds ``on_threshold_n`` and unloaded
once it falls below ``off_threshold_n``; the gap between the two thresholds is
hysteresis, so a contact force that rings around one threshold cannot produce a
burst of events.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from .urdf_builder import SIDES


@dataclass(frozen=True)
class GaitEvent:
    """One gait event.

    Attributes:
        time_s: when it happened (the start of the step that detected it).
        side: ``"right"`` or ``"left"``.
        kind: ``"heel_strike"`` (loading starts) or ``"toe_off"`` (loading ends).
    """

    time_s: float
    side: str
    kind: str


@dataclass
class GaitEventDetector:
    """Hysteresis on each foot's vertical GRF.

    Attributes:
        on_threshold_n: vertical GRF above which a foot becomes loaded, N.
        off_threshold_n: vertical GRF below which a loaded foot is unloaded, N.
    """

    on_threshold_n: float = 20.0
    off_threshold_n: float = 5.0
    loaded: dict[str, bool] = field(default_factory=lambda: {side: False for side in SIDES})
    events: list[GaitEvent] = field(default_factory=list)

    def prime(self, loaded: dict[str, bool]) -> None:
        """Set which feet count as loaded at the start, without recording events."""
        self.loaded = {side: bool(loaded.get(side, False)) for side in SIDES}

    def update(self, time_s: float, vertical_grf_n) -> list[GaitEvent]:
        """Feed the [right, left] vertical GRF at ``time_s``; return the new events."""
        new = []
        loaded = self.loaded
        for side, fz in zip(SIDES, vertical_grf_n.tolist()):
            if loaded[side]:
                if fz < self.off_threshold_n:
                    loaded[side] = False
                    new.append(GaitEvent(time_s, side, "toe_off"))
            elif fz > self.on_threshold_n:
                loaded[side] = True
                new.append(GaitEvent(time_s, side, "heel_strike"))
        if new:
            self.events.extend(new)
        return new
