"""The experiments of Inamura et al.'s Mimesis Model paper on the synthetic whole-body data.

* :mod:`~replication.inamura.paper`: Table 1 as printed, from ``data/paper/inamura_table1.csv``.
* :mod:`~replication.inamura.recognition`: Sec. 5.1, Table 1 by leave-one-out, with the
  discrete proto-symbols and, for comparison, the continuous HMMs of the Huang chapters.
* :mod:`~replication.inamura.nodes`: Sec. 5.4, the generation error E_theta against the
  number of nodes (Fig. 8) and the generated right shoulder yaw (Fig. 9).
* :mod:`~replication.inamura.generation_study` (Sec. 3.3, the GA against the exact best
  path), :mod:`~replication.inamura.development_study` and
  :mod:`~replication.inamura.loop_sweep` (Sec. 4.2, the mimesis loop): each a command.
* :mod:`~replication.inamura.results`: the rows of ``data/results/inamura/*.csv``;
  ``python -m replication.inamura`` writes them; :mod:`~replication.inamura.command`: the
  ``--out`` option every Inamura command shares.
* :mod:`~replication.inamura.claims`: the paper's claims judged by rules fixed before
  the runs, ``claims.csv``; :mod:`~replication.inamura.figures`: the chapters' figures.
"""
