"""The route section of a scenario: waypoints, lateral diverts and no-fly zones (Sec. IV.A).

:class:`Route` says how each episode's route is made. With its defaults there is none and the
vehicle flies the great circle of Eq. 15, as in every scenario of the paper. Otherwise an
episode carries waypoints, fixed or drawn relative to its own great circle, and circular
no-fly zones, fixed or drawn; the zones are then passed by waypoints from the planner of
:func:`hgg.core.zones.plan_route`. It is reached through :mod:`hgg.model.params`.
"""

from __future__ import annotations

from dataclasses import dataclass

from hgg.model.params_checks import PUBLIC_MODULE, check, check_finite, check_range

__all__ = ["LATERAL_SIDES", "Route", "VARIABLE_LENGTH_FIELDS"]

LATERAL_SIDES = ("same", "alternate", "independent")
"""Values of :attr:`Route.lateral_sides`."""

VARIABLE_LENGTH_FIELDS = ("waypoints_deg", "zones_deg", "lateral_at")
"""Tuple fields an override may give any number of entries (the others keep their length)."""


@dataclass(frozen=True)
class Route:
    """How each episode's route is made (all defaults: no route, the great circle).

    Attributes:
        waypoints_deg: fixed waypoints as a flat (lon, lat, lon, lat, ...) tuple [deg], in
            the order flown; meant for a fixed start and target.
        zones_deg: fixed no-fly zones as a flat (lon, lat, radius, ...) tuple [deg, deg, km].
        lateral_at: where the drawn lateral waypoints go, as fractions of the way along the
            episode's great circle (each in (0, 1), increasing); empty for none.
        lateral_offset: (min, max) offset of each drawn waypoint from the great circle, as a
            fraction of the initial range [-], drawn uniformly per waypoint.
        lateral_sides: which side of the great circle each drawn waypoint lies on:
            ``same`` (one side drawn per episode), ``alternate`` (the first drawn, then
            alternating) or ``independent`` (drawn per waypoint).
        drop_prob: probability that each drawn waypoint or zone is left out [-], so that a
            training distribution mixes routes of 0 to ``len(lateral_at)`` waypoints, or 0
            to ``zone_count`` zones.
        zone_count: no-fly zones drawn per episode.
        zone_radius_m: (min, max) radius of a drawn zone [m].
        zone_at: (min, max) fractions of the way along the great circle between which the
            drawn zones' centres lie; the window is split evenly, one zone per part.
        zone_offset_m: (min, max) distance of a drawn zone's centre from the great circle
            [m], on a side drawn per zone.
        planner_margin_m: least clearance the planner's waypoints keep from every zone [m].
        kind_weights: (great circle, lateral, zones) weights of the route kind drawn per
            episode; all 0 (the default) applies whichever generator is configured (a
            scenario may configure lateral waypoints or zones, not both, without weights).
    """

    waypoints_deg: tuple[float, ...] = ()
    zones_deg: tuple[float, ...] = ()
    lateral_at: tuple[float, ...] = ()
    lateral_offset: tuple[float, float] = (0.0, 0.0)
    lateral_sides: str = "same"
    drop_prob: float = 0.0
    zone_count: int = 0
    zone_radius_m: tuple[float, float] = (200.0e3, 400.0e3)
    zone_at: tuple[float, float] = (0.3, 0.7)
    zone_offset_m: tuple[float, float] = (0.0, 150.0e3)
    planner_margin_m: float = 50.0e3
    kind_weights: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def __post_init__(self) -> None:
        check_finite(self)
        check(len(self.waypoints_deg) % 2 == 0,
              f"Route.waypoints_deg has {len(self.waypoints_deg)} numbers: it takes (lon, lat) pairs")
        check(len(self.zones_deg) % 3 == 0,
              f"Route.zones_deg has {len(self.zones_deg)} numbers: it takes (lon, lat, radius_km) triples")
        for k in range(1, len(self.waypoints_deg), 2):
            check(abs(self.waypoints_deg[k]) <= 90.0,
                  f"Route.waypoints_deg: waypoint {k // 2} latitude {self.waypoints_deg[k]} beyond +-90 deg")
        for k in range(0, len(self.zones_deg), 3):
            lat, radius = self.zones_deg[k + 1], self.zones_deg[k + 2]
            check(abs(lat) <= 90.0, f"Route.zones_deg: zone {k // 3} latitude {lat} beyond +-90 deg")
            check(radius > 0.0, f"Route.zones_deg: zone {k // 3} radius {radius} km must be positive")
        at = self.lateral_at
        check(all(0.0 < f < 1.0 for f in at), f"Route.lateral_at = {at}: fractions must lie in (0, 1)")
        check(all(a < b for a, b in zip(at, at[1:], strict=False)),
              f"Route.lateral_at = {at}: fractions must increase")
        check_range(self, "lateral_offset")
        check(abs(self.lateral_offset[0]) <= 0.5 and abs(self.lateral_offset[1]) <= 0.5,
              f"Route.lateral_offset = {self.lateral_offset}: at most half the range either way")
        check(self.lateral_sides in LATERAL_SIDES,
              f"Route.lateral_sides = {self.lateral_sides!r}: one of {', '.join(LATERAL_SIDES)}")
        check(0.0 <= self.drop_prob < 1.0, f"Route.drop_prob = {self.drop_prob}: not in [0, 1)")
        check(0 <= self.zone_count <= 4, f"Route.zone_count = {self.zone_count}: 0 to 4")
        check_range(self, "zone_radius_m")
        check(self.zone_radius_m[0] > 0.0, f"Route.zone_radius_m = {self.zone_radius_m}: must be positive")
        check_range(self, "zone_at")
        check(0.0 < self.zone_at[0] and self.zone_at[1] < 1.0,
              f"Route.zone_at = {self.zone_at}: fractions must lie in (0, 1)")
        check_range(self, "zone_offset_m", lo_bound=0.0)
        check(self.planner_margin_m >= 0.0, f"Route.planner_margin_m = {self.planner_margin_m}: must be >= 0")
        check(all(w >= 0.0 for w in self.kind_weights),
              f"Route.kind_weights = {self.kind_weights}: weights must be >= 0")
        check(sum(self.kind_weights) > 0.0 or not (self.lateral and self.zone_count),
              "Route: lateral waypoints and drawn zones both configured; set Route.kind_weights "
              "to draw one kind per episode")
        check(not (self.lateral and self.zones_deg),
              "Route: fixed zones (zones_deg) take the planner's waypoints; they cannot be "
              "combined with drawn lateral waypoints")
        check(not (self.waypoints_deg and (self.lateral or self.zone_count or self.zones_deg)),
              "Route.waypoints_deg is a fixed route: it takes no drawn waypoints or zones beside it")

    @property
    def lateral(self) -> bool:
        """Whether lateral waypoints are drawn."""
        return bool(self.lateral_at)

    @property
    def active(self) -> bool:
        """Whether the section asks for anything but the great circle."""
        return bool(self.waypoints_deg or self.zones_deg or self.lateral or self.zone_count)


Route.__module__ = PUBLIC_MODULE
