"""Named example scenes: the lecture's lit-sphere sequence, built from the Red Book programs it follows.

The lecture's "Example: A lit sphere" shows five pictures: a 2D disk without lighting, a lit 3D sphere, a
shiny sphere, an emissive sphere, and a moving light. The numbers are the lecture's own (mat_amb_diff
(0.1, 0.5, 0.8, 1), mat_specular white with shininess 5, mat_emission (0.3, 0.2, 0.2, 0)) and the Red Book's
light.c / movelight.c (light at (1, 1, 1, 0); a light at (0, 0, 1.5, 1) rotated about x under
glTranslatef(0, 0, -5)). ``translation`` and ``perspective`` are glTranslatef and gluPerspective as GL's 16
column-major numbers.
"""

from __future__ import annotations

import numpy as np

from oracle.matrices import column_major, rotation_x
from oracle.scene import Light, LightModel, Material, Materials, Matrix, Scene, Vertices

BLUE = (0.1, 0.5, 0.8, 1.0)  # the lecture's mat_amb_diff


def translation(x: float, y: float, z: float) -> Matrix:
    """glTranslatef as 16 column-major numbers."""
    return (1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, x, y, z, 1.0)


def perspective(fovy_degrees: float, aspect: float, near: float, far: float) -> Matrix:
    """gluPerspective as 16 column-major numbers."""
    f = 1.0 / np.tan(np.radians(fovy_degrees) / 2.0)
    m = np.zeros((4, 4))
    m[0, 0], m[1, 1] = f / aspect, f
    m[2, 2], m[2, 3] = (far + near) / (near - far), 2.0 * far * near / (near - far)
    m[3, 2] = -1.0
    return column_major(m)


def sphere(slices: int = 16, stacks: int = 8, radius: float = 1.0) -> Vertices:
    """A UV sphere as GL_TRIANGLES, counter-clockwise seen from outside, unit normals."""
    theta = np.linspace(0.0, np.pi, stacks + 1)  # from +z down to -z
    phi = np.linspace(0.0, 2.0 * np.pi, slices + 1)

    def point(i: int, j: int) -> np.ndarray:
        return np.array([np.sin(theta[i]) * np.cos(phi[j]), np.sin(theta[i]) * np.sin(phi[j]), np.cos(theta[i])])

    tris = []
    for i in range(stacks):
        for j in range(slices):
            a, b, c, d = point(i, j), point(i + 1, j), point(i + 1, j + 1), point(i, j + 1)
            if i > 0:
                tris.append((a, b, d))
            if i < stacks - 1:
                tris.append((d, b, c))
    unit = np.round(np.array([p for tri in tris for p in tri]), 6) + 0.0  # short numbers in JSON; no -0.0
    return Vertices(np.concatenate([unit * radius, np.ones((len(unit), 1))], axis=1), unit)


def lecture_scenes(slices: int = 16, stacks: int = 8) -> dict[str, Scene]:
    """The lecture's five lit-sphere pictures as scenes, in the lecture's order."""
    shape = sphere(slices, stacks)
    view = translation(0.0, 0.0, -5.0)
    proj = perspective(40.0, 1.0, 1.0, 20.0)
    common = {"modelview": view, "projection": proj, "viewport": (0, 0, 64, 64)}
    blue = Material(ambient=BLUE, diffuse=BLUE)
    sun = Light(index=0, position=(1.0, 1.0, 1.0, 0.0))
    colored = Vertices(shape.position, shape.normal, np.tile(BLUE, (len(shape), 1)))
    shiny = Material(ambient=BLUE, diffuse=BLUE, specular=(1.0, 1.0, 1.0, 1.0), shininess=5.0)
    spin = translation(0.0, 0.0, -5.0)
    spin_m = np.asarray(spin).reshape(4, 4).T @ rotation_x(30.0)
    return {
        "unlit_disk": Scene(lighting=False, vertices=colored, **common),
        "lit_sphere": Scene(lights=(sun,), material=Materials(blue, blue), vertices=shape, **common),
        "shiny_sphere": Scene(lights=(sun,), material=Materials(shiny, shiny), vertices=shape, **common),
        "emissive_sphere": Scene(
            lights=(sun,),
            material=Materials(*(Material(ambient=BLUE, diffuse=BLUE, specular=(1.0, 1.0, 1.0, 1.0), shininess=5.0,
                                          emission=(0.3, 0.2, 0.2, 0.0)),) * 2),
            vertices=shape, **common),
        "moving_light": Scene(
            lights=(Light(index=0, position=(0.0, 0.0, 1.5, 1.0), modelview=column_major(spin_m)),),
            light_model=LightModel(local_viewer=True),
            material=Materials(shiny, shiny),
            vertices=shape, **common),
    }
