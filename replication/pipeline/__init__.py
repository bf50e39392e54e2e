"""The machinery that serves both papers; it imports neither paper's folder.

* :mod:`~replication.pipeline.cache`: the results cache (``cached``): keys (sources, data,
  pins) and locks.
* :mod:`~replication.pipeline.parallel`: ``parallel_map`` over both cores or Dask.
* :mod:`~replication.pipeline.output`: results files written whole or not at all.
* :mod:`~replication.pipeline.execution`: the book's chapters executed two at a time.
* :mod:`~replication.pipeline.notebook_cache`: the book's notebook cache guard.
* :mod:`~replication.pipeline.notebook`: helpers the chapters share (style, tables).
* :mod:`~replication.pipeline.cache_files`: the cache's tag and ``make clean``.
* :mod:`~replication.pipeline.store`: the committed results store, read before the cache.
* :mod:`~replication.pipeline.serialize`: its portable encoding (JSON and ``.npy``, no pickles).
* :mod:`~replication.pipeline.store_tasks`: ``make store``, ``make verify``, the tests' check.
"""
