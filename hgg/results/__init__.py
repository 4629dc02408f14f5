"""Results: tables, figures, statistics and the paper's published values, from saved CSVs.

Nothing here flies an episode or trains: the modules read per-episode results written by
:mod:`hgg.evaluation` and turn them into Tables 7, 8, 10 and 11, the figures and the page.

* :mod:`~hgg.results.episodes`: reading and checking ``episodes.csv``;
* :mod:`~hgg.results.stats`: interval estimators (Wilson, Student-t, CEP);
* :mod:`~hgg.results.summary`: per-scenario statistics, comparisons, shortfalls;
* :mod:`~hgg.results.display`: numbers as printed, headers, the table files;
* :mod:`~hgg.results.tables`: the comparison tables of a run and of a results folder;
* :mod:`~hgg.results.page`: the results page (``docs/results.md``);
* :mod:`~hgg.results.figures`: the paper's figures;
* :mod:`~hgg.results.paper`: the paper's published rows.

Their command lines are :mod:`hgg.cli.tables` and :mod:`hgg.cli.figures`.
"""
