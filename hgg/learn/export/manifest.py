"""``manifest.json`` of a flight export: what every input and output means, and digests.

No torch here (the export controllers read it). The observation layout is Eq. 19 of the paper
as :func:`hgg.model.kernel` computes it; the action is Eq. 3's rate command.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

from hgg.common.provenance import file_digest
from hgg.model.params import Scenario

__all__ = ["FORMAT", "MANIFEST", "ManifestError", "action_fields", "check_file",
           "observation_fields", "read_manifest", "sha256"]

FORMAT = "hgg-flight-export-1"
"""``format`` entry of the manifest."""
MANIFEST = "manifest.json"


class ManifestError(ValueError):
    """A manifest that is missing an entry or whose digest does not match its file."""


def sha256(path: str | Path) -> str:
    """SHA-256 (hex) of a file's bytes (:func:`hgg.common.provenance.file_digest`).

    Raises:
        FileNotFoundError: no such file.
    """
    digest = file_digest(path)
    if digest is None:
        raise FileNotFoundError(f"{path}: no such file")
    return digest


def observation_fields(s: Scenario) -> list[dict[str, Any]]:
    """Observation elements in order, with units, for a scenario's observation settings."""
    sim = s.simulation
    track = sim.velocity_error_frame == "track"
    axes = ("along", "left", "up") if track else ("east", "north", "up")
    frame = ("the reference track's frame (along, to its left, up)" if track
             else "the local east-north-up frame")
    m = s.mission
    profile = (f"|v_ref| = V_targ + (V_init - V_targ)(1 - exp(-d / {m.vref_tau_m:g} m)) (Eq. 18a), "
               + ("V_init = V_targ + (V0 - V_targ) / (1 - exp(-d0 / tau)) from the initial speed "
                  "V0 and range d0, so that |v_ref| starts at V0 (vref_through_start)"
                  if m.vref_through_start else "V_init the initial speed")
               + (f"; V_init then returns to V0 as V0 + (V_init - V0) exp(-t / {m.vref_decay_s:g} s), "
                  "t the flight time (vref_decay_s)" if m.vref_decay_s > 0 else ""))
    out: list[dict[str, Any]] = [{"name": f"v_err_{ax}", "unit": "m/s",
            "meaning": f"velocity-field error v - v_ref, {ax} component, in {frame}; {profile}"}
           for ax in axes]
    out += [
        {"name": "d", "unit": "m", "meaning": "ground range to the target"},
        {"name": "V", "unit": "m/s", "meaning": "speed relative to the rotating Earth"},
        {"name": "psi_err", "unit": "rad", "meaning": "heading error psi - psi_ref in [-pi, pi)"},
        {"name": "h_err", "unit": "m", "meaning": "altitude error h - h_target"},
        {"name": "alpha", "unit": "rad", "meaning": "angle of attack"},
        {"name": "sigma", "unit": "rad", "meaning": "bank angle"},
    ]
    if sim.rotation_inputs:
        out += [{"name": f"omega_{ax}", "unit": "1",
                 "meaning": f"unit vector of the Earth's angular velocity, {ax} component"}
                for ax in axes]
    for i, f in enumerate(out):
        f["index"] = i
    return out


def action_fields(s: Scenario) -> list[dict[str, Any]]:
    """The two action elements: what they command, their scale and the env's rules."""
    a, v = s.actuator, s.vehicle
    mirror = (" In the mirror frame (mirror_frame true) the bank command is negated for "
              "episodes whose track midpoint lies south of the equator.")
    return [
        {"index": 0, "name": "bank_rate", "range": [-1.0, 1.0], "rate_cmd_unit": "rad/s",
         "scale_deg_s": a.bank_rate_max_deg_s,
         "scale_rad_s": math.radians(a.bank_rate_max_deg_s),
         "meaning": "bank-angle rate command = action * scale (Eq. 3)"
                    + (mirror if s.simulation.mirror_frame else "")},
        {"index": 1, "name": "aoa_rate", "range": [-1.0, 1.0], "rate_cmd_unit": "rad/s",
         "scale_deg_s": a.aoa_rate_max_deg_s,
         "scale_rad_s": math.radians(a.aoa_rate_max_deg_s),
         "meaning": "angle-of-attack rate command = action * scale (Eq. 3); the env ignores it "
                    f"(holds alpha at {v.aoa_hold_deg} deg) while V >= {v.aoa_hold_speed_mps} m/s"},
    ]


def read_manifest(path: str | Path) -> dict[str, Any]:
    """A manifest's contents.

    Raises:
        ManifestError: unreadable, or not a flight-export manifest.
    """
    try:
        m = json.loads(Path(path).read_text())
    except (OSError, ValueError) as exc:
        raise ManifestError(f"{path}: unreadable manifest ({exc})") from None
    if not isinstance(m, dict) or m.get("format") != FORMAT or "files" not in m:
        raise ManifestError(f"{path}: not an hgg flight-export manifest (format {FORMAT})")
    return m


def check_file(model: Path) -> dict[str, Any] | None:
    """The manifest beside an exported file, after checking the file's sha256 against it.

    Returns:
        The manifest, or None when the folder has none (the file is flown as it is).

    Raises:
        ManifestError: the manifest does not list the file, or its digest differs.
    """
    mpath = model.parent / MANIFEST
    if not mpath.is_file():
        return None
    m = read_manifest(mpath)
    entry = m["files"].get(model.name)
    if not isinstance(entry, dict) or "sha256" not in entry:
        raise ManifestError(f"{mpath} does not list {model.name}; refusing a file it "
                            "does not vouch for")
    got = sha256(model)
    if got != entry["sha256"]:
        raise ManifestError(f"{model}: sha256 {got} does not match {mpath} "
                            f"({entry['sha256']}); the file was changed after export")
    return m
