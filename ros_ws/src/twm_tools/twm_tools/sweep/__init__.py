"""Parameter sweeps over scenarios (``twm sweep``): many engine runs, one table of results.

* :mod:`~twm_tools.sweep.spec`: the sweep file format, its validation, and its expansion into runs;
* :mod:`~twm_tools.sweep.runs`: one run (content-addressed id, the task a worker executes);
* :mod:`~twm_tools.sweep.metrics`: what is measured in each run, and how;
* :mod:`~twm_tools.sweep.results`: the per-run records and the results table (Parquet, CSV);
* :mod:`~twm_tools.sweep.plots`: the metrics over the swept axes (PNG);
* :mod:`~twm_tools.sweep.cluster`: the runs as Dask tasks (an embedded LocalCluster or a scheduler).
"""
