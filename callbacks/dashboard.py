"""The TensorBoard mission dashboard: a custom-scalars layout, check scatters, and a launcher.

Every ``hgg train`` run adds a :class:`DashboardCallback`. At the start of training it writes
the custom-scalars layout of :func:`layout` into the run's event files, so TensorBoard's
"Custom Scalars" tab shows two views:

* **Mission**: success and violation rates (training episodes, checks, validation and
  monitored scenarios), terminal miss (mean with a mean +- sd margin; mean, median and max),
  terminal altitude and speed errors, each constraint's peaks against its limit, and the
  reward and episode-length series of the paper's Fig. 4.
* **Optimisation**: the approximate KL against the servo's target, learning rate and the
  servo's factor, clip range, action standard deviation and explained variance.

During training it adds the few tags those charts need and nothing else logs: the miss
margins (mean -+ sd, of the rollout's episodes and of each check), the path-constraint limits
of the training scenario, and the servo's KL target. Each check of a
:class:`~callbacks.evaluation.DeterministicEvalCallback` is handed to it
(:meth:`DashboardCallback.add_check`); with a drawing function it draws the episodes that
check flew as the Fig. 6 scatter and error histograms, logged as an image
(``eval/fig6_accuracy``).

``python -m callbacks.dashboard --logdir runs`` (``make tensorboard``) starts TensorBoard with
the Custom Scalars tab first, so that it opens on the Mission view.
"""

from __future__ import annotations

import sys
from collections.abc import Callable
from typing import Any

import numpy as np
from stable_baselines3.common.callbacks import BaseCallback

from callbacks.check_flight import Check

__all__ = ["DashboardCallback", "layout", "LIMIT_TAGS", "plugin_order", "main"]

LIMIT_TAGS = {"heating": "limit/heating_w_m2", "dyn_pressure": "limit/dyn_pressure_pa",
              "load": "limit/load_mps2"}
"""Tags of the path-constraint limits [W/m^2, Pa, m/s^2], logged so charts can draw them."""

_ONLY_TB = ("stdout", "log", "json", "csv")


def layout() -> dict[str, dict[str, list[Any]]]:
    """The custom-scalars layout: category -> chart title -> ``[kind, tags]``.

    ``kind`` is ``"Multiline"`` (tags are regular expressions) or ``"Margin"`` (value,
    lower, upper), as :meth:`torch.utils.tensorboard.SummaryWriter.add_custom_scalars`
    takes them. Categories appear in this order, Mission first.
    """
    peaks = {
        "heating": ("Heating-rate peak vs limit (W/m^2)", "peak_heating_w_m2"),
        "dyn_pressure": ("Dynamic-pressure peak vs limit (Pa)", "peak_dyn_pressure_pa"),
        "load": ("Load peak vs limit (m/s^2)", "peak_load_mps2"),
    }
    mission: dict[str, list[Any]] = {
        "Success and violation rate (training episodes)": [
            "Multiline", [r"^episode/success_rate$", r"^episode/violation_rate$"]],
        "Success and violation rate (checks, validation)": [
            "Multiline", [r"^eval/success_rate$", r"^eval/violation_rate$",
                          r"^val/.*/success_rate$"]],
        "Monitored scenarios: success rate": ["Multiline", [r"^monitor/.*/success_rate$"]],
        "Miss (training episodes): mean +- sd (m)": [
            "Margin", ["episode/miss_m_mean", "episode/miss_m_lo", "episode/miss_m_hi"]],
        "Miss (training episodes): mean, median, max (m)": [
            "Multiline", [r"^episode/miss_m_(mean|median|max)$"]],
        "Miss (checks): mean +- sd (m)": [
            "Margin", ["eval/miss_mean_m", "eval/miss_lo_m", "eval/miss_hi_m"]],
        "Miss (checks, validation, monitored): mean and max (m)": [
            "Multiline", [r"^eval/miss_(mean|max)_m$", r"^val/.*/miss_(mean|max)_m$",
                          r"^monitor/.*/miss_(mean|max)_m$"]],
        "Terminal altitude error (m)": [
            "Multiline", [r"^episode/alt_err_m_(mean|max)$", r"^eval/alt_err_mean_m$"]],
        "Terminal speed error (m/s)": [
            "Multiline", [r"^episode/speed_err_mps_(mean|max)$", r"^eval/speed_err_mean_mps$",
                          r"^monitor/.*/speed_err_mean_mps$"]],
    }
    for key, (title, col) in peaks.items():
        mission[title] = ["Multiline", [rf"^episode/{col}_(mean|max)$",
                                        f"^{LIMIT_TAGS[key]}$"]]
    mission["Fig. 4: reward mean, SD, min"] = [
        "Multiline", [r"^episode/return_(mean|std|min)$"]]
    mission["Fig. 4: steps per episode, mean and max"] = [
        "Multiline", [r"^episode/length_(mean|max)$"]]
    optimisation: dict[str, list[Any]] = {
        "Approximate KL vs target": ["Multiline", [r"^train/approx_kl$", r"^servo/kl_target$"]],
        "Learning rate": ["Multiline", [r"^train/learning_rate$"]],
        "Servo learning-rate factor": ["Multiline", [r"^servo/lr_factor$"]],
        "Clip range": ["Multiline", [r"^train/clip_range$", r"^train/clip_fraction$"]],
        "Action std": ["Multiline", [r"^train/std$"]],
        "Explained variance": ["Multiline", [r"^train/explained_variance$"]],
        "Losses": ["Multiline", [r"^train/(loss|policy_gradient_loss|value_loss)$"]],
    }
    return {"Mission": mission, "Optimisation": optimisation}


def _writer(logger: Any) -> Any:
    """The SummaryWriter of an SB3 logger's TensorBoard output (None without one)."""
    from stable_baselines3.common.logger import TensorBoardOutputFormat

    for fmt in getattr(logger, "output_formats", ()):
        if isinstance(fmt, TensorBoardOutputFormat):
            return fmt.writer
    return None


def _figure_image(fig: Any) -> np.ndarray:
    """A matplotlib figure as an (H, W, 3) uint8 array, closing the figure."""
    import matplotlib.pyplot as plt

    fig.set_dpi(80)
    fig.canvas.draw()
    rgb = np.asarray(fig.canvas.buffer_rgba())[..., :3].copy()
    plt.close(fig)
    return rgb


class DashboardCallback(BaseCallback):
    """Write the dashboard's layout and the extra tags its charts need (module docstring).

    It reads no other callback: what it draws is handed to it. ``hgg train`` passes the KL
    servo's target and the Fig. 6 drawing function, and adds :meth:`add_check` to each
    :class:`~callbacks.evaluation.DeterministicEvalCallback`'s ``check_listeners``.

    Args:
        kl_target: the KL servo's target, logged as ``servo/kl_target`` at every rollout
            (None: no servo, nothing logged).
        figure: draws a check's episodes as the paper's Fig. 6:
            ``figure(episodes, scenario_name, title) -> matplotlib Figure``, ``episodes`` a
            DataFrame with columns ``miss_north_m``, ``miss_east_m``, ``alt_err_m``,
            ``speed_err_mps`` and ``scenario``. None: no image.
        verbose: SB3 verbosity.
    """

    def __init__(self, kl_target: float | None = None,
                 figure: Callable[[Any, str, str], Any] | None = None,
                 verbose: int = 0) -> None:
        super().__init__(verbose)
        self.kl_target = None if kl_target is None else float(kl_target)
        self.figure = figure
        self._checks: list[Check] = []
        self.layout_written = False
        self.images = 0

    def add_check(self, check: Check) -> None:
        """Take a finished check; it is logged at the end of the rollout it ended."""
        self._checks.append(check)

    def _init_callback(self) -> None:
        w = _writer(self.logger)
        if w is not None:
            w.add_custom_scalars(layout())
            w.flush()
            self.layout_written = True

    def _on_step(self) -> bool:
        return True

    def _limits(self) -> dict[str, float]:
        from hgg.model.params import Simulation

        sim = Simulation()
        try:
            scen = self.training_env.get_attr("scenario")[0]  # type: ignore[union-attr]
            sim = scen.simulation
        except (AttributeError, IndexError, TypeError):
            pass  # an env without a scenario: Eq. 8's limits
        return {"heating": sim.heating_max_w_m2, "dyn_pressure": sim.dyn_pressure_max_pa,
                "load": sim.load_max_mps2}

    def _on_rollout_end(self) -> None:
        rec = self.logger.record
        vals = self.logger.name_to_value
        for key, tag in LIMIT_TAGS.items():
            rec(tag, self._limits()[key], exclude=_ONLY_TB)
        mean, sd = vals.get("episode/miss_m_mean"), vals.get("episode/miss_m_std")
        if mean is not None and sd is not None:
            rec("episode/miss_m_lo", float(mean) - float(sd), exclude=_ONLY_TB)
            rec("episode/miss_m_hi", float(mean) + float(sd), exclude=_ONLY_TB)
        if self.kl_target is not None:
            rec("servo/kl_target", self.kl_target, exclude=_ONLY_TB)
        checks, self._checks = self._checks, []
        for check in checks:
            s = check.summary
            rec("eval/miss_lo_m", s["miss_mean_m"] - s["miss_std_m"], exclude=_ONLY_TB)
            rec("eval/miss_hi_m", s["miss_mean_m"] + s["miss_std_m"], exclude=_ONLY_TB)
            if self.figure is not None:
                self._log_scatter(check)

    def _log_scatter(self, check: Check) -> None:
        """Log Fig. 6 of the episodes the check flew, as an image."""
        import pandas as pd
        from stable_baselines3.common.logger import Image

        assert self.figure is not None
        infos = check.infos
        df = pd.DataFrame({k: [i[k] for i in infos] for k in
                           ("miss_north_m", "miss_east_m", "alt_err_m", "speed_err_mps")})
        df["scenario"] = check.scenario
        fig = self.figure(df, check.scenario, f"Check at {self.num_timesteps:,} steps:")
        self.logger.record("eval/fig6_accuracy", Image(_figure_image(fig), "HWC"),
                           exclude=_ONLY_TB)
        self.images += 1


def plugin_order() -> list[Any]:
    """TensorBoard's default plugins with Custom Scalars moved first after the core plugin:
    the frontend opens on the first active dashboard of this list."""
    from tensorboard import default
    from tensorboard.plugins.custom_scalar.custom_scalars_plugin import CustomScalarsPlugin

    plugins = list(default.get_plugins())
    plugins.remove(CustomScalarsPlugin)
    plugins.insert(1, CustomScalarsPlugin)
    return plugins


def main(argv: list[str] | None = None) -> int:
    """Start TensorBoard with the Custom Scalars tab first (``make tensorboard``).

    Arguments are TensorBoard's own (``--logdir runs --port 6006 ...``).
    """
    from tensorboard import program

    tb = program.TensorBoard(plugins=plugin_order())
    tb.configure(argv=[sys.argv[0], *(sys.argv[1:] if argv is None else argv)])
    return int(tb.main() or 0)


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
