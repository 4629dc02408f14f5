"""``hgg sweep``: robustness curves, success and miss against one parameter, per controller.

What a sweep flies and writes: :mod:`hgg.experiments.sweep`. Here every argument is checked
(the parameter and its values, every point's scenario, the output places, the controllers)
before the first episode is flown.
"""

from __future__ import annotations

import argparse
import math
import time

from hgg.cli import args as checks
from hgg.cli.options import add_common_arguments, check_common, eval_kwargs
from hgg.common.errors import UsageError
from hgg.evaluation.factory import build_checked
from hgg.experiments import sweep as sw
from hgg.model.params import ParameterError, parameter_names
from hgg.model.scenarios import get_scenario

__all__ = ["add_arguments", "run"]


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Arguments of ``hgg sweep``."""
    p.add_argument("--param", default=None,
                   help=f"parameter to vary: any --set name, or a group ({', '.join(sw.GROUPS)})")
    p.add_argument("--values", default=None,
                   help="comma-separated values in the parameter's units, e.g. 0,0.05,0.1")
    p.add_argument("--standard", action="store_true",
                   help="the standard set of curves (make robustness) instead of --param")
    p.add_argument("--controllers", default="policy,lqr",
                   help="comma-separated controller kinds (policy, lqr, module:factory, ...)")
    p.add_argument("--base", default="Optim", help="base scenario (default Optim)")
    p.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                   help="override a base-scenario parameter at every point (repeatable)")
    add_common_arguments(p, 1000)
    p.add_argument("--model", default=None, help="policy file (default: the shipped policy)")
    p.add_argument("--reference", default=None, help="the LQR's reference trajectory")
    p.add_argument("--out", default=None, help="results folder (sweep.csv, figures)")
    p.add_argument("--page", default=None, help="also write the robustness page (Markdown)")


def _values(text: str) -> tuple[float, ...]:
    out = []
    for part in text.split(","):
        part = part.strip()
        if not part:
            continue
        try:
            v = float(part)
        except ValueError:
            raise UsageError(f"--values: {part!r} is not a number") from None
        if not math.isfinite(v):
            raise UsageError(f"--values: {part!r} is not a finite number")
        out.append(v)
    if not out:
        raise UsageError("--values names no value; give comma-separated numbers, e.g. 0,0.1")
    if len(set(out)) != len(out):
        raise UsageError(f"--values repeats a value: {text}")
    return tuple(out)


def _controller_list(text: str) -> list[str]:
    kinds = [k.strip() for k in text.split(",") if k.strip()]
    if not kinds:
        raise UsageError("--controllers names no controller; e.g. policy,lqr")
    dup = sorted({k for k in kinds if kinds.count(k) > 1})
    if dup:
        raise UsageError(f"--controllers names {', '.join(dup)} twice")
    return kinds


def _curves(args: argparse.Namespace) -> list[sw.Curve]:
    if args.standard:
        if args.param is not None or args.values is not None:
            raise UsageError("--standard flies the standard set; leave out --param and --values")
        return list(sw.STANDARD)
    if args.param is None:
        raise UsageError("give --param NAME and --values V1,V2,... (or --standard)")
    if not sw.known_parameter(args.param):
        raise UsageError(f"--param: unknown parameter {args.param!r}; valid: "
                         f"{', '.join(list(sw.GROUPS) + sorted(parameter_names()))}")
    if args.values is None:
        raise UsageError("--values V1,V2,... is required with --param")
    std = {c.param: c for c in sw.STANDARD}.get(args.param)
    vals = _values(args.values)
    if std is not None:  # keep the standard curve's labels, with the values asked for
        return [sw.Curve(std.param, vals, std.title, std.axis, std.scale)]
    return [sw.Curve(args.param, vals, args.param, args.param)]


def run(args: argparse.Namespace) -> int:
    """Run ``hgg sweep``: check every argument, then fly, then write the folder."""
    from hgg.evaluation.factory import check_controller_choice

    curves = _curves(args)
    checks.scenario_name("--base", args.base)
    check_common(args)
    base_over = checks.parse_overrides(args.set)
    try:
        base = get_scenario(args.base, base_over)
    except ParameterError as exc:
        raise UsageError(f"--set: {exc}") from None
    for c in curves:
        clash = set(sw.GROUPS.get(c.param, (c.param,))) & set(base_over)
        if clash:
            raise UsageError(f"--set {', '.join(sorted(clash))}: the sweep sets it at every "
                             "point")
        sw.point_scenarios(base, c)  # every point's parameters are refused here, not later
    if args.out is None:
        raise UsageError("--out DIR is required (the results folder to write)")
    checks.output_folder("--out", args.out)
    if args.page:
        checks.output_file("--page", args.page)
    kinds = _controller_list(args.controllers)
    paths = {"policy": args.model, "lqr": args.reference}
    specs = {k: check_controller_choice(k, paths.get(k)) for k in kinds}
    built = {k: build_checked(s) for k, s in specs.items()}
    kw = eval_kwargs(args)
    # Workers rebuild a controller from its spec; in-process runs use the one built here.
    ctrls = {k: (specs[k] if (args.workers > 1 or args.backend == "ray") else built[k])
             for k in kinds}

    t0 = time.perf_counter()
    table, episodes = sw.sweep(curves, ctrls, base, args.episodes, args.seed, **kw)
    wall = time.perf_counter() - t0
    from hgg.common.provenance import provenance
    from hgg.evaluation.factory import controller_provenance

    models = {k: controller_provenance(built[k], specs[k]).get("model_path") for k in kinds}
    record = provenance(label="sweep", base=args.base, base_overrides=base_over,
                        curves=[{"param": c.param, "values": list(c.values),
                                 "fixed": dict(c.fixed)} for c in curves],
                        controllers=kinds, models=models, episodes_per_point=args.episodes,
                        seed=args.seed, workers=args.workers, backend=args.backend,
                        chunk_size=args.chunk_size, wall_time_s=round(wall, 3))
    dest, figs = sw.write_folder(args.out, table, episodes, curves, record, args.base)
    if args.page:
        print(f"wrote {sw.render_page(table, curves, args.page, figs, record)}")
    for c in curves:
        for k in kinds:
            print(f"{c.param}: {sw.drop_sentence(table, c, k, unit=sw.unit_of(c))}")
    print(f"hgg sweep: {len(table)} points x {args.episodes} episodes in {wall:.0f} s; "
          f"wrote {dest / 'sweep.csv'}")
    return 0
