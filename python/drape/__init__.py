"""drape, a cloth simulator, from Python.

    import drape
    s = drape.Simulation("hanging", overrides={"cloth.grid": [30, 30]})
    s.run(10)
    s.positions        # (N, 3) float64, metres; read-only, refreshed after every step
    s.stats()          # the current frame's stats.csv row, as a dict
    d = drape.Simulation({"cloth": {"grid": [10, 10], "size": [1.0, 1.0]},
                          "simulation": {"fps": 60, "substeps": 20}})   # a dict scene

Simulation(scene) takes a scene file, a built-in name (drape.scenes()) or a dict with the
scene file's tables. Errors in a scene or an override raise drape.SceneError (a ValueError)
with the CLI's message (file:line:column and the key); a blow-up raises drape.BlowUpError (a
RuntimeError); a file that cannot be read or written raises drape.FileError (an OSError). All
three derive from drape.Error; a dict value with no TOML form raises drape.SceneError naming
its key. Simulation.run and .step release the GIL, so Python threads can drive several
simulations at once; Ctrl-C stops a run between two frames (KeyboardInterrupt). See
docs/python.md.
"""

import os
import re

from . import _drape, _toml
from ._drape import BlowUpError, Error, FileError, SceneError, materials, scenes

__all__ = ["Simulation", "Error", "SceneError", "BlowUpError", "FileError", "materials",
           "scenes", "lab"]

_LINE = re.compile(r":(\d+):(\d+):")


def _line(error):
    """The scene line an error names (its file:line:column), or None."""
    m = _LINE.search(str(error))
    return int(m.group(1)) if m else None


SceneError.line = property(_line, doc="the scene file's line the message names, or None")


def _scene_values(write, values, prefix=""):
    """write(values) as TOML; a value with no TOML form is a SceneError naming its key."""
    try:
        return write(values)
    except _toml.ValueTypeError as e:
        raise SceneError(f"{prefix}{e}") from None


class Simulation(_drape.Simulation):
    """A scene's simulation: Simulation(scene, overrides=None, base_dir=None).

    scene: a scene file's path, a built-in scene's name, or a dict of the scene's tables
    (as the file's; an array of tables, such as [[collider]] or [[pin]], is a list of dicts),
    e.g. {"cloth": {"grid": [10, 10], "size": [1.0, 1.0], "center": [0.0, 1.0, 0.0]},
          "simulation": {"substeps": 20},
          "pin": [{"select": "corner:top-left"}]}
    overrides: {"key.path": value} as `drape run --set key.path=value` (values as in TOML).
    base_dir: where a dict scene's meshes are found (default: the built-in assets).

    step() advances one frame (the scene's substeps); run(frames, callback=None) advances
    `frames` frames and calls callback(sim) after each, which returns True or None to go on and
    False to stop. Reading the state (stats(), positions, ...) from another thread while run()
    steps waits for the frame being stepped. Points and directions must be finite (ValueError),
    particle indices in range (IndexError).
    positions, velocities, rest_positions (N x 3) and triangles (T x 3) are NumPy arrays; the
    state is structure of arrays in C++, so they are packed mirrors the binding refreshes after
    every step and edit (the same array object on every read, no copy per read). positions,
    rest_positions and triangles are read-only; velocities may be written and is taken at the
    next step. A cut or a tear that adds particles makes new arrays (read them again).
    """

    def __init__(self, scene="drape", overrides=None, base_dir=None):
        sets = _scene_values(_toml.overrides, overrides)
        if isinstance(scene, dict):
            super().__init__(_scene_values(_toml.document, scene, "scene dict: "), sets, True,
                             os.fspath(base_dir) if base_dir else "")
        else:
            super().__init__(os.fspath(scene), sets, False, "")

    def __repr__(self):
        return (f"<drape.Simulation {self.name!r}: {len(self.positions)} particles, "
                f"frame {self.frame}, t = {self.time:.4g} s>")


from . import lab  # noqa: E402  (lab uses the names above)
