"""``hgg export``: a trained policy as flight-software files (policy.onnx, policy.npz,
manifest.json; the work: :mod:`hgg.learn.export.write`, the guide: ``docs/deploy.md``)."""

from __future__ import annotations

import argparse

__all__ = ["add_arguments", "run"]


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Arguments of ``hgg export``."""
    p.add_argument("--model", default=None,
                   help="policy folder, SB3/rl_zoo3 .zip or run folder (default: the shipped "
                   "policy)")
    p.add_argument("--out", required=True,
                   help="folder to write policy.onnx, policy.npz and manifest.json into")
    p.add_argument("--dtype", choices=("float32", "float64"), default="float32",
                   help="the network's precision in both files: float32 (as trained, the "
                   "default) or float64 (the parameters cast exactly; the closed loop then "
                   "reproduces torch flown in float64 to well under 1 cm, docs/deploy.md)")


def run(args: argparse.Namespace) -> int:
    """Export, self-check and print what was written."""
    from pathlib import Path

    from hgg.cli import args as checks
    from hgg.common.errors import ModelRefusedError, UsageError

    checks.output_folder("--out", args.out)
    if args.model is not None and not Path(args.model).exists():
        raise ModelRefusedError(f"{args.model}: no such policy file or folder")
    try:
        from hgg.learn.export.write import export_for_flight
    except ImportError as exc:
        raise UsageError(f"hgg export needs onnx and onnxruntime: pip install 'hgg[deploy]' "
                         f"({exc})") from None
    from hgg.learn.policy_io import PolicyLoadError

    try:
        m = export_for_flight(args.model, args.out, args.dtype)
    except PolicyLoadError as exc:
        raise ModelRefusedError(str(exc)) from exc
    out = Path(args.out)
    for name, entry in m["files"].items():
        print(f"wrote {out / name} ({entry['bytes']} bytes, sha256 {entry['sha256'][:12]}...)")
    precision = "" if m["dtype"] == "float32" else f"{m['dtype']} network, "
    print(f"wrote {out / 'manifest.json'}: ONNX opset {m['onnx']['opset']}, {precision}"
          f"{len(m['observation']['fields'])} observations, state "
          f"{m['recurrent_state']['layers']} x {m['recurrent_state']['hidden']} (h, c), "
          f"guidance period {m['guidance_period_s']} s; self-check max |action diff| "
          f"{m['self_check_max_abs_action_diff']:.2g}")
    return 0
