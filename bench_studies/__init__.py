"""Parametric studies of the bench (``bench study SPEC.yaml``): a base scenario swept over keys, each point a
``bench run --analyse`` computed in-process, in parallel on a local process pool or on a Dask cluster, cached by
the hash of its resolved input, gathered into ``study.csv`` / ``study.json`` and figures like the paper's
Figs. 8-10 (and a Fig. 2-like map).  ROS-free; see docs/studies.md.

Modules: ``spec`` (the study file, typed and validated), ``point`` (one point: run + second law), ``cache``
(finished points by content hash), ``executors`` (serial, process pool, Dask), ``study`` (orchestration,
gathering), ``figures``.
"""
