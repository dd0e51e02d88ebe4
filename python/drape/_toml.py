"""Python values as TOML text: the scene dicts and overrides that drape's C++ loader reads.

Only what a scene needs (tables, arrays of tables, strings, numbers, booleans, arrays); the
standard library reads TOML (tomllib) but does not write it.
"""

import json
import math
import re

_BARE = re.compile(r"^[A-Za-z0-9_-]+$")


def key(name):
    name = str(name)
    return name if _BARE.match(name) else json.dumps(name)


def value(v):
    """One TOML value: strings quoted (JSON's escapes are TOML's), floats with all digits."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{key(k)} = {value(x)}" for k, x in v.items()) + "}"
    if hasattr(v, "item"):  # a NumPy scalar
        return value(v.item())
    raise TypeError(f"{type(v).__name__} has no TOML form: {v!r}")


def _is_table_array(v):
    return isinstance(v, (list, tuple)) and len(v) > 0 and all(isinstance(x, dict) for x in v)


def _table(d, path, out):
    for k, v in d.items():
        if not isinstance(v, dict) and not _is_table_array(v):
            out.append(f"{key(k)} = {value(v)}")
    for k, v in d.items():
        name = path + [key(k)]
        if isinstance(v, dict):
            out.append(f"\n[{'.'.join(name)}]")
            _table(v, name, out)
        elif _is_table_array(v):
            for item in v:
                out.append(f"\n[[{'.'.join(name)}]]")
                _table(item, name, out)


def document(d):
    """A dict of dicts (tables) and lists of dicts (arrays of tables) as a TOML document."""
    out = []
    _table(d, [], out)
    return "\n".join(out) + "\n"


def overrides(o):
    """{"simulation.substeps": 40} (or ["simulation.substeps=40"]) as `--set` texts."""
    if o is None:
        return []
    if isinstance(o, dict):
        return [f"{k}={value(v)}" for k, v in o.items()]
    if isinstance(o, (list, tuple)):
        return [str(x) for x in o]
    raise TypeError("overrides: a dict {'key.path': value} or a list of 'key.path=value'")
