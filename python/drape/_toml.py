"""Python values as TOML text: the scene dicts and overrides that drape's C++ loader reads.

Only what a scene needs (tables, arrays of tables, strings, numbers, booleans, arrays); the
standard library reads TOML (tomllib) but does not write it.
"""

import json
import math
import re

class ValueTypeError(TypeError):
    """A value with no TOML form; the message names it (its key) and what was expected."""


_BARE = re.compile(r"^[A-Za-z0-9_-]+$")


def key(name):
    name = str(name)
    return name if _BARE.match(name) else json.dumps(name)


def value(v, where="value"):
    """One TOML value: strings quoted (JSON's escapes are TOML's), floats with all digits.

    NumPy arrays are written as their lists (a 1-D array as an array of numbers) and NumPy
    scalars as numbers. `where` names the value in the TypeError a value with no TOML form gets.
    """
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
        return "[" + ", ".join(value(x, f"{where}[{i}]") for i, x in enumerate(v)) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{key(k)} = {value(x, f'{where}.{k}')}" for k, x in v.items()) + "}"
    if type(v).__module__ == "numpy" and hasattr(v, "tolist"):  # an array or a scalar
        return value(v.tolist(), where)
    raise ValueTypeError(f"{where}: a {type(v).__name__} ({v!r}) has no TOML form; expected a "
                    "number, a string, a bool, a list (or a 1-D NumPy array) or a dict")


def _is_table_array(v):
    return isinstance(v, (list, tuple)) and len(v) > 0 and all(isinstance(x, dict) for x in v)


def _table(d, path, out):
    for k, v in d.items():
        if not isinstance(v, dict) and not _is_table_array(v):
            out.append(f"{key(k)} = {value(v, '.'.join(path + [str(k)]))}")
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
        return [f"{k}={value(v, f'override {k}')}" for k, v in o.items()]
    if isinstance(o, (list, tuple)):
        return [str(x) for x in o]
    raise TypeError("overrides: a dict {'key.path': value} or a list of 'key.path=value'")
