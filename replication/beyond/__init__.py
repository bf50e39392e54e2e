"""Beyond the paper (chapter 13), built on Huang's experiments (:mod:`replication.huang`).

* :mod:`~replication.beyond.instructions`: instructions in words, sessions of attempts
  (``python -m replication instruct``).
* :mod:`~replication.beyond.four_way`: two- and four-way mixtures of the primitives.
* :mod:`~replication.beyond.regressors`: other regressors than the paper's line.
"""
