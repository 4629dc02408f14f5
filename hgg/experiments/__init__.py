"""Experiments built from the layers below: studies, sweeps, eval-all, demo and benchmarks.

Each module composes training, evaluation and results into one job that a command of
:mod:`hgg.cli` (or ``make``) runs.
"""
