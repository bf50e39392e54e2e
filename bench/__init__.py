"""Benchmarks: each ``bench_<area>.py`` module has a ``main()`` that prints measured figures.

Run them all with ``python -m bench``. Benchmarks measure; they do not assert.
"""
