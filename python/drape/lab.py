"""The textile lab's two standard tests (include/drape/lab.h), returning dicts.

    drape.lab.cantilever("denim")["rigidity"]          # N*m, ASTM D1388
    drape.lab.drape("silk", edge=0.01)["coefficient"]  # DC, Cusick (BS 5058 / ISO 9073-9)

`overrides` change the generated scene as `drape lab ... --set` does, e.g.
{"material.density": 0.3, "material.bend_warp": 2e-5}.
"""

from . import _drape, _toml


def cantilever(material="default", direction="warp", segments=40, width=0.025, overrides=None):
    """ASTM D1388: the overhang at 41.5 degrees, the bending length c and G = W g c^3.

    Returns overhang and bending_length (m), weight (N/m^2), rigidity and material_rigidity
    (N*m), frames (to rest, all tries) and tries (each overhang tried: overhang, tip_drop,
    tip_reach in m, chord_angle in degrees, frames).
    """
    return _drape._cantilever(material, direction, int(segments), float(width),
                              _toml.overrides(overrides))


def drape(material="default", edge=0.0075, specimen=0.30, disk=0.18, overrides=None):
    """Cusick drape test: a specimen of diameter `specimen` (m) on a `disk` (m) support.

    Returns coefficient (DC), nodes (folds), shadow_area, specimen_area, disk_area (m^2),
    frames (to rest), particles, pixel (m) and shadow (the top view, a uint8 image: 0 shadow,
    160 disk, 255 background).
    """
    return _drape._drape(material, float(edge), float(specimen), float(disk),
                         _toml.overrides(overrides))
