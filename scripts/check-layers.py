#!/usr/bin/env python3
"""The layer rule of docs/architecture.md, checked on every #include of the tree.

Each folder sits on a floor and includes only what is below it (or in its own folder). The
public headers in include/drape/ belong to the floor of the code that defines them. Exits 1,
naming each include that runs upward, sideways between peers, or that apps/ and python/ make
into src/.

    scripts/check-layers.py [ROOT]
"""
import pathlib
import re
import sys

# Floor of each part of the library, lowest first. Parts on the same floor are peers: they do
# not include each other.
FLOORS = {
    "core": 0,  # include/drape/ data types: settings, error, model, state, kinematics, frame_data
    "io": 1,  # low-level readers: OBJ, TOML, embedded assets, the binary buffer
    "model": 2,  # topology and rest state
    "collision": 3,
    "tearing": 3,
    "solvers": 4,
    "sim": 5,  # Simulation: the step and its stages
    "output": 5,  # writers and caches; a peer of sim: they know nothing of each other
    "scene": 7,  # the scene loader (TOML -> Settings)
    "drape": 8,  # include/drape/drape.h: the core library's umbrella
    "lab": 9,
    "render": 9,
    "apps": 10,
    "python": 10,
}

# The public headers and the part that defines each.
PUBLIC = {
    "settings.h": "core",
    "error.h": "core",
    "kinematics.h": "core",
    "model.h": "core",
    "state.h": "core",
    "frame_data.h": "core",
    "solvers.h": "solvers",
    "collider_meshes.h": "collision",
    "simulation.h": "sim",
    "output.h": "output",
    "cache.h": "output",
    "scene.h": "scene",
    "drape.h": "drape",
    "lab.h": "lab",
    "render.h": "render",
}

# The readers know the settings and errors only.
IO_PUBLIC = {"settings.h", "error.h"}

INCLUDE = re.compile(r'^\s*#\s*include\s*([<"])([^">]+)[">]')


def part_of(path: pathlib.Path, root: pathlib.Path) -> str | None:
    rel = path.relative_to(root).parts
    if rel[0] == "include":
        return PUBLIC.get(rel[-1])
    if rel[0] == "src":
        return rel[1]
    if rel[0] in ("apps", "python"):
        return rel[0]
    return None


def target_of(kind: str, name: str, here: pathlib.Path, root: pathlib.Path):
    """(part, is_src) of an included header of the tree, or None for a system header."""
    if name.startswith("drape/"):
        return PUBLIC.get(name[len("drape/"):], "unknown"), False
    first = name.split("/")[0]
    if kind == '"' and first in FLOORS and (root / "src" / name).exists():
        return first, True
    if kind == '"' and (here.parent / name).exists():
        return None  # a header beside the file (apps' own, a folder's own)
    return None


def main() -> int:
    root = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else ".").resolve()
    files = [p for d in ("include", "src", "apps", "python") for p in (root / d).rglob("*")
             if p.suffix in (".h", ".cpp")]
    problems = []
    for path in sorted(files):
        part = part_of(path, root)
        if part is None:
            problems.append(f"{path.relative_to(root)}: not on any floor (add it to scripts/check-layers.py)")
            continue
        if part not in FLOORS:
            problems.append(f"{path.relative_to(root)}: folder '{part}' has no floor")
            continue
        for line_no, line in enumerate(path.read_text().splitlines(), 1):
            m = INCLUDE.match(line)
            if not m:
                continue
            target = target_of(m.group(1), m.group(2), path, root)
            if target is None:
                continue
            to, is_src = target
            where = f"{path.relative_to(root)}:{line_no}: includes {m.group(2)}"
            if to == "unknown":
                problems.append(f"{where}, a public header with no floor")
            elif part in ("apps", "python") and is_src:
                problems.append(f"{where}: {part}/ uses the public API only")
            elif part == "io" and not is_src and m.group(2)[len("drape/"):] not in IO_PUBLIC:
                problems.append(f"{where}: the readers know settings.h and error.h only")
            elif to != part and FLOORS[to] >= FLOORS[part]:
                problems.append(f"{where} ({to}, floor {FLOORS[to]}) from {part} (floor {FLOORS[part]})")
    for p in problems:
        print(p)
    if problems:
        print(f"{len(problems)} include(s) break the layer rule (docs/architecture.md)")
        return 1
    print(f"{len(files)} files: every include runs downwards")
    return 0


if __name__ == "__main__":
    sys.exit(main())
