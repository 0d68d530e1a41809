"""Sweeps at scale: grids of configs (:mod:`cimp.sweep.grid`), resumable jobs keyed by the
hash of their config (:mod:`cimp.sweep.jobs`), run on Dask distributed with progress
(:mod:`cimp.sweep.engine`), and Monte Carlo robustness studies
(:mod:`cimp.sweep.robustness`). Dask is an optional dependency (``pip install
'cimp[distributed]'``); ``--workers 0`` runs serially without it."""
