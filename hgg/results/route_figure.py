"""The ground-track figure of the route scenarios: flown tracks, waypoints, zones, targets.

One panel per scenario, longitude against latitude [deg]. Each controller's recorded episode
is a line; the route's waypoints are diamonds, its no-fly zones shaded circles (drawn as
their true small circles on the sphere, so they look oval away from the equator), the start a
dot and the target a star. Coastlines are left out: the toolkit's Earth is a sphere with no
geography.
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
import pandas as pd

from hgg.core.geometry import destination

__all__ = ["ground_tracks", "zone_outline"]


def zone_outline(lon: float, lat: float, radius_m: float, earth_radius_m: float,
                 n: int = 181) -> tuple[np.ndarray, np.ndarray]:
    """Longitudes and latitudes [deg] of the small circle of a zone (centre [rad], radius [m])."""
    headings = np.linspace(0.0, 2.0 * np.pi, n)
    lon2, lat2 = destination(lon, lat, headings, radius_m / earth_radius_m)
    return np.degrees(lon2), np.degrees(lat2)


def _unwrap(lon_deg: np.ndarray) -> np.ndarray:
    """Longitudes made continuous (no jump at +-180 deg) for plotting."""
    return np.degrees(np.unwrap(np.radians(lon_deg)))


def ground_tracks(tracks: Mapping[str, Sequence[pd.DataFrame]], out: str | os.PathLike[str],
                  earth_radius_m: float = 6378.0e3) -> Path:
    """Draw the ground-track figure.

    Args:
        tracks: scenario name -> the recorded trajectories to draw
            (:func:`hgg.evaluation.record_trajectory` frames, each with ``attrs["episode"]``
            and a ``controller`` column), in panel order.
        out: the PNG to write.
        earth_radius_m: sphere radius for the zone outlines [m].

    Returns:
        The path written.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    n = max(len(tracks), 1)
    cols = min(3, n)
    rows = (n + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(5.2 * cols, 3.6 * rows), squeeze=False)
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for ax, (name, runs) in zip(axes.ravel(), tracks.items(), strict=False):
        for k, df in enumerate(runs):
            ep = df.attrs.get("episode")
            lon = _unwrap(np.degrees(df["theta"].to_numpy()))
            lat = np.degrees(df["phi"].to_numpy())
            ax.plot(lon, lat, color=colours[k % len(colours)], lw=1.2,
                    label=str(df["controller"].iloc[0]))
            if ep is None or k:
                continue  # the route is drawn once, from the first run (all fly the same one)
            mid = float(np.median(lon))

            def near(x: np.ndarray | float, mid: float = mid) -> np.ndarray:
                """Longitudes [deg] moved by whole turns to the track's side of the date line."""
                x = np.asarray(x, dtype=float)
                return x - 360.0 * np.round((np.mean(x) - mid) / 360.0)

            for z in ep.zones:
                zl, za = zone_outline(z.lon, z.lat, z.radius, earth_radius_m)
                ax.fill(near(_unwrap(zl)), za, color="tab:red", alpha=0.25, lw=0)
            for wl, wa in ep.waypoints:
                ax.plot(near(np.degrees(wl)), np.degrees(wa), "D", color="k", ms=5)
            ax.plot(lon[0], lat[0], "o", color="k", ms=4)
            ax.plot(near(np.degrees(ep.target_lon)), np.degrees(ep.target_lat), "*", color="k",
                    ms=10)
        ax.set_title(name)
        ax.set_xlabel("longitude [deg]")
        ax.set_ylabel("latitude [deg]")
        ax.set_aspect("equal", adjustable="datalim")
        ax.grid(alpha=0.3)
    for ax in axes.ravel()[len(tracks):]:
        ax.axis("off")
    handles, labels = axes.ravel()[0].get_legend_handles_labels()
    if handles:
        fig.legend(handles, labels, loc="lower center", ncol=len(labels), frameon=False)
    fig.tight_layout(rect=(0.0, 0.05, 1.0, 1.0))
    path = Path(out)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
