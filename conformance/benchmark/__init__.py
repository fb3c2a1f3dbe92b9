"""``litmus bench``: speed against accuracy for every method, sweeps through the hard regions, the pixel
side (tessellation against per-pixel lighting) and verdict stability.

Modules: ``methods`` (every way to light a scene, one call each), ``accuracy`` (the seeded input set and
errors against the mpmath reference), ``throughput``, ``sweeps``, ``tessellation``, ``verdict_stability``,
``charts`` (matplotlib, and the Pareto front), ``cli`` (the command; its options in ``options``).
"""
