"""Reading reference velocity-field profiles (``Mission.vref_profile``), for the kernel.

The file format and the way profiles are recorded are described in :mod:`hgg.experiments.tracking`. The
reader lives here, beside :mod:`hgg.model.params`, so that the kernel can use it without importing
the envs and policies that recording a profile needs.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from hgg.model.params_checks import ParameterError

__all__ = ["PROFILE_KEYS", "load_profile"]

PROFILE_KEYS = ("range_m", "speed_mps", "fpa_rad", "heading_offset_rad")
"""The arrays of a profile file, in the column order :func:`load_profile` returns."""


def load_profile(path: str | Path) -> np.ndarray:
    """Read and check a profile; returns an (M, 4) array in the order of :data:`PROFILE_KEYS`.

    Raises:
        ParameterError: missing file or key, wrong shapes, non-finite values, or a range
            column that is not strictly ascending.
    """
    p = Path(path)
    if not p.is_file():
        raise ParameterError(f"reference profile {str(p)!r} does not exist")
    try:
        with np.load(p) as z:
            cols = [np.asarray(z[k], dtype=np.float64) for k in PROFILE_KEYS]
    except KeyError as exc:
        raise ParameterError(
            f"reference profile {str(p)!r} lacks {exc}; needs {PROFILE_KEYS}") from exc
    except (OSError, ValueError) as exc:
        raise ParameterError(f"reference profile {str(p)!r} is not a readable .npz: {exc}") from exc
    m = cols[0].shape
    if len(m) != 1 or m[0] < 2 or any(c.shape != m for c in cols):
        raise ParameterError(f"reference profile {str(p)!r}: columns must be 1-D, equal, >= 2 long")
    prof = np.stack(cols, axis=1)
    if not np.isfinite(prof).all():
        raise ParameterError(f"reference profile {str(p)!r} holds non-finite values")
    if not (np.diff(prof[:, 0]) > 0).all():
        raise ParameterError(f"reference profile {str(p)!r}: range_m must be strictly ascending")
    return prof
