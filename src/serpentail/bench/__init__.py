"""``serpentail bench``: the speed of the statics, as ratios against baselines run alongside.

One module per concern:

- :mod:`~serpentail.bench.cases`: the benchmark's cases (Section 5, the fine sweep, the
  scaling tails);
- :mod:`~serpentail.bench.timing`: repeated wall-clock timing and its summaries;
- :mod:`~serpentail.bench.methods`: the methods compared, as calls on one case;
- :mod:`~serpentail.bench.baseline`: the naive SLSQP-FD baseline;
- :mod:`~serpentail.bench.agreement`: how far two methods' results are apart;
- :mod:`~serpentail.bench.scaling`: the cost against the number of joints;
- :mod:`~serpentail.bench.startup`: start-up times in fresh processes;
- :mod:`~serpentail.bench.machine`: the machine, in short;
- :mod:`~serpentail.bench.run`: :func:`~serpentail.bench.run.run_benchmark` and
  :class:`~serpentail.bench.run.BenchConfig`;
- :mod:`~serpentail.bench.report`: the printed tables.

The developer's instrumentation (CPU contention, kernel profiles, the detailed machine)
is in ``benchmarks/`` of the repository, not in the installed package.
"""
