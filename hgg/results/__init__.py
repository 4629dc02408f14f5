"""Results: tables, figures, statistics and the paper's published values, from saved CSVs.

Nothing here flies an episode or trains: the modules read per-episode results written by
:mod:`hgg.evaluation` and turn them into Tables 7, 8, 10 and 11, the figures and the page.
"""
