"""The experiments of Inamura et al.'s Mimesis Model paper on the synthetic whole-body data.

* :mod:`~replication.inamura.paper`: Table 1 as printed, from ``data/paper/inamura_table1.csv``.
* :mod:`~replication.inamura.recognition`: Sec. 5.1, Table 1 by leave-one-out, with the
  discrete proto-symbols and, for comparison, the continuous HMMs of the Huang chapters.
* :mod:`~replication.inamura.nodes`: Sec. 5.4, the generation error E_theta against the
  number of nodes (Fig. 8) and the generated right shoulder yaw (Fig. 9).
* :mod:`~replication.inamura.results`: the rows of ``data/results/inamura/*.csv``;
  ``python -m replication.inamura`` writes them.
* :mod:`~replication.inamura.claims`: the paper's claims judged by rules fixed before
  the runs, ``claims.csv``.
"""
