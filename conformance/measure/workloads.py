"""The scenes measurements are made on, and the timer they share."""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np

from oracle.scene import Light, Material, Materials, Scene, Vertices


def benchmark_scene(n_lights: int, n_vertices: int, seed: int = 0) -> Scene:
    """The hard case for throughput: positional spot lights with attenuation and specular, random lit points."""
    rng = np.random.default_rng(seed)
    lights = tuple(
        Light(index=i, position=(*rng.uniform(-3.0, 3.0, 2), float(rng.uniform(1.0, 4.0)), 1.0),
              diffuse=(1.0, 0.9, 0.8, 1.0), specular=(1.0, 1.0, 1.0, 1.0),
              spot_direction=(0.0, 0.0, -1.0), spot_cutoff=60.0, spot_exponent=8.0,
              linear_attenuation=0.1, quadratic_attenuation=0.01)
        for i in range(n_lights)
    )
    xy = rng.uniform(-1.0, 1.0, (n_vertices, 2))
    position = np.concatenate([xy, np.zeros((n_vertices, 1)), np.ones((n_vertices, 1))], axis=1)
    normal = rng.normal(size=(n_vertices, 3))
    normal[:, 2] = np.abs(normal[:, 2])
    normal /= np.linalg.norm(normal, axis=1, keepdims=True)
    material = Material(specular=(1.0, 1.0, 1.0, 1.0), shininess=32.0)
    return Scene(lights=lights, material=Materials(material, material), primitive="points",
                 vertices=Vertices(position, normal))


def timed_runs(fn: Callable[[], object], repeat: int) -> list[float]:
    """Seconds of each of ``repeat`` calls of ``fn``."""
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return times


def small_scene(seed: int) -> Scene:
    """1 light, 3 vertices."""
    rng = np.random.default_rng(seed)
    pos = np.c_[rng.uniform(-0.9, 0.9, (3, 2)), np.zeros(3), np.ones(3)]
    return Scene(lights=(Light(index=0, position=(0.2, 0.3, 2.0, 1.0)),), vertices=Vertices(pos, [[0, 0, 1]] * 3))


def spot_triangles_scene(n: int, lights: int = 8, seed: int = 0) -> Scene:
    """``lights`` spot lights with attenuation, specular on, ``n`` vertices (rounded down to triangles)."""
    rng = np.random.default_rng(seed)
    n -= n % 3
    pos = np.c_[rng.uniform(-0.95, 0.95, (n, 2)), rng.uniform(-0.5, 0.5, n), np.ones(n)]
    normal = rng.normal(size=(n, 3))
    normal[:, 2] = np.abs(normal[:, 2])
    ls = tuple(Light(index=i, position=(np.cos(i), np.sin(i), 2.0, 1.0), diffuse=(0.1, 0.1, 0.1, 1),
                     specular=(0.1, 0.1, 0.1, 1), spot_direction=(0, 0, -1), spot_cutoff=60.0, spot_exponent=2.0,
                     linear_attenuation=0.1) for i in range(lights))
    return Scene(lights=ls, material=Materials(Material(specular=(1, 1, 1, 1), shininess=20)), normalize=True,
                 vertices=Vertices(pos, normal))
