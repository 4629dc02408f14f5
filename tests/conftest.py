"""Shared helpers for the simulator tests.

The reference formulas here are written from the spherical-trigonometry textbooks, not copied
from :mod:`hgg.core.geometry`, so the tests compare the package against an independent source.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np
import pytest
from hypothesis import settings

from hgg.model import kernel as kn
from hgg.model.scenarios import get_scenario

# Property tests draw the same examples on every run (same seed, same result), so CI cannot
# pass on one run and fail on the next.
settings.register_profile("hgg", derandomize=True)
settings.load_profile("hgg")

R_EARTH = 6378.0e3
MU = 3.986004418e14
D2R = math.pi / 180.0


def _gc_distance(lon1: float, lat1: float, lon2: float, lat2: float, radius: float = R_EARTH) -> float:
    """Great-circle distance by the vector (atan2 of cross and dot) formula [m]."""
    a = np.array([math.cos(lat1) * math.cos(lon1), math.cos(lat1) * math.sin(lon1), math.sin(lat1)])
    b = np.array([math.cos(lat2) * math.cos(lon2), math.cos(lat2) * math.sin(lon2), math.sin(lat2)])
    return radius * math.atan2(float(np.linalg.norm(np.cross(a, b))), float(a @ b))


def _gc_bearing(lon1: float, lat1: float, lon2: float, lat2: float) -> float:
    """Initial great-circle course from point 1 to point 2, measured from east towards north.

    The navigation formula gives the azimuth beta from north, clockwise; the heading of the
    paper's Eq. 1 is psi = pi/2 - beta, wrapped to [-pi, pi).
    """
    dlon = lon2 - lon1
    beta = math.atan2(
        math.sin(dlon) * math.cos(lat2),
        math.cos(lat1) * math.sin(lat2) - math.sin(lat1) * math.cos(lat2) * math.cos(dlon),
    )
    return _wrap(math.pi / 2 - beta)


def _wrap(a: float) -> float:
    return (a + math.pi) % (2 * math.pi) - math.pi


@pytest.fixture(scope="session")
def gc_distance() -> Callable[..., float]:
    """Independent great-circle distance (lon1, lat1, lon2, lat2[, radius]) -> metres."""
    return _gc_distance


@pytest.fixture(scope="session")
def gc_bearing() -> Callable[..., float]:
    """Independent initial great-circle heading (0 = east, pi/2 = north) in radians."""
    return _gc_bearing


@pytest.fixture(scope="session")
def wrap() -> Callable[[float], float]:
    """Wrap an angle to [-pi, pi)."""
    return _wrap


def make_constants(scenario: str = "Ideal", **overrides: Any) -> np.ndarray:
    """The kernel's scenario constant vector for a named scenario with overrides."""
    return kn.scenario_constants(get_scenario(scenario, overrides or None))


def make_params(
    mass: float = 1043.05,
    area: float = 3.9122,
    cl_scale: float = 1.0,
    cd_scale: float = 1.0,
    rho_scale: float = 1.0,
    gain_bank: float = 1.0,
    gain_aoa: float = 1.0,
    v_init: float = 7450.0,
) -> np.ndarray:
    """A per-episode parameter row for the kernel (no divert, target at the origin)."""
    p = np.zeros(kn.NP)
    p[kn.P_MASS], p[kn.P_AREA] = mass, area
    p[kn.P_CL_SCALE], p[kn.P_CD_SCALE], p[kn.P_RHO_SCALE] = cl_scale, cd_scale, rho_scale
    p[kn.P_GAIN_BANK], p[kn.P_GAIN_AOA] = gain_bank, gain_aoa
    p[kn.P_DIV_TIME] = math.inf
    p[kn.P_VINIT] = v_init
    return p


@pytest.fixture(scope="session")
def kernel_arrays() -> Callable[..., tuple[np.ndarray, np.ndarray]]:
    """Factory ``(scenario="Ideal", params=None, **overrides) -> (P, C)`` for kernel calls."""

    def build(scenario: str = "Ideal", params: dict[str, float] | None = None, **overrides: Any):
        return make_params(**(params or {})), make_constants(scenario, **overrides)

    return build
