"""Every measurement litmus makes of itself and of GL implementations: speed against accuracy.

- ``study``: ``litmus bench``, every method's speed against its accuracy in one run, with the sweeps, the
  tessellation study and verdict stability (``methods``: every way to light a scene, one call each;
  ``method_accuracy``: the seeded inputs and errors against the mpmath reference; ``throughput``;
  ``sweeps``; ``tessellation``; ``verdict_stability``; ``charts``: matplotlib, the Pareto front).
- ``oracle_speed``: ``litmus bench oracle``, the oracle's paths against GL's own lighting
  (``gl_lighting_timer``: the child process that times a real GL).
- ``probe_speed``: ``litmus bench probes``, each probe's throughput and the process boundary's cost.
- ``oracle_accuracy``: ``litmus bench oracle-accuracy``, the oracle's error against mpmath in ulp.
- ``run_profile``: a pytest plugin that splits a conformance run's wall time.
"""

BENCH_BACKENDS = ("osmesa-llvmpipe", "osmesa-softpipe", "egl-llvmpipe", "egl")
"""The backends ``litmus bench`` measures unless told otherwise."""
BENCH_PARTS = ("accuracy", "throughput", "sweeps", "tessellation", "stability")
"""The parts of ``litmus bench``; all but the last run by default."""
