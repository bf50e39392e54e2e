"""The experiments of Huang, Bryson & Inamura (ROBIO 2013) on the iCub.

* :mod:`~replication.huang.paper`: Tables I-IV as printed, from ``data/paper/``.
* :mod:`~replication.huang.scenarios`: the two scenarios and every constant fixed before a
  trial (seeds, grids, the scene rule).
* :mod:`~replication.huang.experiment`: Tables I-IV end to end (motions, trials, success
  sets, the line, the success maps); :mod:`~replication.huang.robustness` (physics
  variants), :mod:`~replication.huang.thresholds` (thresholds moved),
  :mod:`~replication.huang.scene_sensitivity` (other stand tops),
  :mod:`~replication.huang.controls` (the positive controls and their gate),
  :mod:`~replication.huang.lift` (chapter 5), :mod:`~replication.huang.selection`
  (chapter 3's cross-validation).
* :mod:`~replication.huang.tables` (rows), :mod:`~replication.huang.claims` (the paper's
  claims judged), :mod:`~replication.huang.prose` (the book's sentences).
* :mod:`~replication.huang.figures`, :mod:`~replication.huang.learning_figures`.
* :mod:`~replication.huang.reproduce`: ``python -m replication reproduce``.
"""
