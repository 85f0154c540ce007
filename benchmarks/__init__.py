"""Benchmarks: measurements that write generated result files into ``benchmarks/results/``.

* ``benchmarks.perf``: speed (the core against a baseline commit, env throughput, the thesis
  run, rendering, the soak);
* ``benchmarks.validation``: accuracy against analytic solutions, references and other
  integrators, and the valid range of the model;
* ``benchmarks.studies``: one-off investigations behind statements in ``docs/``.

Run one with ``python -m benchmarks.<set>.<name> [args]``, or a set's standard suite with
``python -m benchmarks <set>`` (``make bench`` runs ``perf``).
"""
