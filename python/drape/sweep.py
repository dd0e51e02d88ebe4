"""Sweeps: many drape cases as tasks on Dask distributed.

    /usr/bin/python3 -m drape.sweep SWEEP.toml --out DIR [--scheduler tcp://HOST:PORT]
    drape sweep SWEEP.toml --out DIR            (the CLI runs this module)

SWEEP.toml (see README.md, "Sweeps"):

    [sweep]
    kind = "run"            # "run" (a scene), "drape" or "cantilever" (the lab's tests)
    scene = "hanging"       # run: a scene file (relative to this file) or a built-in name
    frames = 30             # run: frames per case
    material = "denim"      # lab: the library material
    samples = 8             # [random] only: how many cases
    seed = 1                # [random] only
    threads = 1             # solver threads per case (simulation.threads)

    [fixed]                 # parameters every case gets
    "simulation.substeps" = 40

    # then exactly one of:
    [grid]                  # every combination
    "material.density" = [0.1, 0.2]
    [[case]]                # a list of cases
    "material.density" = 0.1
    [random]                # seeded samples: {min, max[, log = true]} or a list to choose from
    "material.bend_warp" = {min = 1e-6, max = 1e-4, log = true}

A parameter is a scene key (as `--set`), or for the lab one of the test's options (material,
edge, specimen, disk; material, direction, segments, width); for runs, "scene" and "frames".

Each case is one Dask task: a LocalCluster on this machine (a worker process per core, one
thread each) unless --scheduler names a running scheduler. DIR/results.csv gets a row per case
as it finishes: its parameters, status (ok, blew up, bad input, error, worker lost), figures
and folder (DIR/cases/ID). A case's drape error is its row, never the end of the sweep; a worker
that dies has its cases rerun by Dask (after distributed.scheduler.allowed-failures deaths a
case is "worker lost"). Running the same command again skips the cases already done.
"""

import argparse
import csv
import hashlib
import itertools
import json
import math
import os
import random
import sys
import time
import tomllib
import uuid

DONE = ("ok", "blew up", "bad input")  # statuses a rerun keeps; others are run again
KINDS = {"run": ("scene", "frames"), "drape": ("material", "edge", "specimen", "disk"),
         "cantilever": ("material", "direction", "segments", "width")}
FIGURES = {"run": ["max_strain", "penetrations", "self_intersections", "ms_per_frame", "frames"],
           "drape": ["dc", "nodes", "frames", "particles"],
           "cantilever": ["rigidity", "bending_length", "overhang", "frames"]}


class SweepError(ValueError):
    """A sweep file or option that is wrong: the message says where and what."""


# ---- the sweep file -------------------------------------------------------------------------

def _flatten(table, prefix="", leaf=lambda v: False):
    out = {}
    for k, v in table.items():
        name = f"{prefix}{k}"
        if isinstance(v, dict) and not leaf(v):
            out.update(_flatten(v, name + ".", leaf))
        else:
            out[name] = v
    return out


def _sample(where, spec, rng):
    if isinstance(spec, list):
        if not spec:
            raise SweepError(f"{where}: an empty list to choose from")
        return spec[rng.randrange(len(spec))]
    if not isinstance(spec, dict) or not {"min", "max"} <= spec.keys():
        raise SweepError(f"{where}: a range {{min = A, max = B[, log = true]}} or a list")
    lo, hi = spec["min"], spec["max"]
    if not (isinstance(lo, (int, float)) and isinstance(hi, (int, float)) and lo <= hi):
        raise SweepError(f"{where}: min and max are numbers with min <= max")
    if spec.get("log", False):
        if lo <= 0:
            raise SweepError(f"{where}: a log range needs min > 0")
        return math.exp(rng.uniform(math.log(lo), math.log(hi)))
    if isinstance(lo, int) and isinstance(hi, int) and spec.get("integer", False):
        return rng.randint(lo, hi)
    return rng.uniform(lo, hi)


def _expand(doc, where):
    modes = [m for m in ("grid", "case", "random") if m in doc]
    if len(modes) != 1:
        raise SweepError(f"{where}: give exactly one of [grid], [[case]] or [random] "
                         f"(found {', '.join(modes) or 'none'})")
    fixed = _flatten(doc.get("fixed", {}))
    if modes == ["grid"]:
        grid = _flatten(doc["grid"])
        for k, v in grid.items():
            if not isinstance(v, list) or not v:
                raise SweepError(f"{where}: [grid] {k}: a non-empty list of values")
        combos = itertools.product(*grid.values())
        return [{**fixed, **dict(zip(grid.keys(), c))} for c in combos]
    if modes == ["case"]:
        if not isinstance(doc["case"], list):
            raise SweepError(f"{where}: [[case]] is an array of tables")
        return [{**fixed, **_flatten(c)} for c in doc["case"]]
    sweep = doc.get("sweep", {})
    samples, seed = sweep.get("samples"), sweep.get("seed", 0)
    if not isinstance(samples, int) or samples < 1:
        raise SweepError(f"{where}: [random] needs [sweep] samples = N (N >= 1)")
    rng = random.Random(seed)
    ranges = _flatten(doc["random"], leaf=lambda v: "min" in v or "max" in v)
    return [{**fixed, **{k: _sample(f"{where}: [random] {k}", s, rng) for k, s in ranges.items()}}
            for _ in range(samples)]


def load(path):
    """The sweep file as (settings, cases): settings from [sweep], cases a list of dicts."""
    try:
        with open(path, "rb") as f:
            doc = tomllib.load(f)
    except OSError as e:
        raise SweepError(f"{path}: cannot read: {e.strerror}") from None
    except tomllib.TOMLDecodeError as e:
        raise SweepError(f"{path}: {e}") from None
    sweep = dict(doc.get("sweep", {}))
    kind = sweep.setdefault("kind", "run")
    if kind not in KINDS:
        raise SweepError(f"{path}: [sweep] kind: run, drape or cantilever, not {kind!r}")
    unknown = set(sweep) - {"kind", "scene", "frames", "material", "samples", "seed", "threads"}
    if unknown:
        raise SweepError(f"{path}: [sweep] unknown key {sorted(unknown)[0]!r}")
    scene = sweep.get("scene", "drape")
    here = os.path.join(os.path.dirname(os.path.abspath(path)), str(scene))
    sweep["scene"] = here if os.path.isfile(here) else scene
    sweep.setdefault("frames", 60)
    sweep.setdefault("material", "default")
    sweep.setdefault("threads", 1)
    return sweep, _expand(doc, path)


def case_id(kind, params):
    text = json.dumps([kind, params], sort_keys=True, default=str)
    return hashlib.sha1(text.encode()).hexdigest()[:12]


# ---- one case, on a worker ------------------------------------------------------------------

def _split(kind, settings, params):
    """The case's test options (from [sweep], then its parameters) and its scene overrides."""
    options = {k: settings[k] for k in KINDS[kind] if k in settings}
    overrides = {"simulation.threads": settings["threads"]}
    for k, v in params.items():
        (options if k in KINDS[kind] else overrides)[k] = v
    return options, overrides


def _run_figures(options, overrides, folder):
    import drape
    sim = drape.Simulation(options["scene"], overrides=overrides)
    rows = []
    sim.run(int(options["frames"]), callback=lambda s: rows.append(s.stats()))
    with open(os.path.join(folder, "stats.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]) if rows else ["frame"])
        w.writeheader()
        w.writerows(rows)
    return {"max_strain": max((r["max_strain"] for r in rows), default=0.0),
            "penetrations": max((r["collider_penetrations"] for r in rows), default=0),
            "self_intersections": max((r["self_intersections"] for r in rows), default=0),
            "ms_per_frame": sum(r["step_ms"] for r in rows) / max(len(rows), 1),
            "frames": len(rows)}


def _write_pgm(path, image):
    """A binary PGM (Netpbm P5) of a uint8 image."""
    with open(path, "wb") as f:
        f.write(b"P5\n%d %d\n255\n" % (image.shape[1], image.shape[0]))
        f.write(image.tobytes())


def _lab_figures(kind, options, overrides, folder):
    import drape
    if kind == "drape":
        r = drape.lab.drape(overrides=overrides, **options)
        _write_pgm(os.path.join(folder, "shadow.pgm"), r["shadow"])
        return {"dc": r["coefficient"], "nodes": r["nodes"], "frames": r["frames"],
                "particles": r["particles"]}
    r = drape.lab.cantilever(overrides=overrides, **options)
    return {"rigidity": r["rigidity"], "bending_length": r["bending_length"],
            "overhang": r["overhang"], "frames": r["frames"]}


def run_case(kind, settings, params, folder):
    """Runs one case; every drape error is a status, so the task itself never fails."""
    import drape
    os.makedirs(folder, exist_ok=True)
    start = time.perf_counter()
    row = {"status": "ok", "error": ""}
    try:
        options, overrides = _split(kind, settings, params)
        if kind == "run":
            row.update(_run_figures(options, overrides, folder))
        else:
            row.update(_lab_figures(kind, options, overrides, folder))
    except drape.BlowUpError as e:
        row.update(status="blew up", error=str(e))
    except (drape.SceneError, drape.FileError, ValueError, TypeError) as e:  # a parameter
        row.update(status="bad input", error=str(e))
    except Exception as e:  # a bug, not the case's fault: recorded, and rerun next time
        row.update(status="error", error=f"{type(e).__name__}: {e}")
    row["seconds"] = round(time.perf_counter() - start, 3)
    with open(os.path.join(folder, "case.json"), "w") as f:
        json.dump({"kind": kind, "params": params, **row}, f, indent=1, default=str)
    return row


# ---- results.csv ----------------------------------------------------------------------------

class Results:
    """DIR/results.csv: the rows kept from an earlier run, then one appended per finished case."""

    def __init__(self, path, columns):
        self.path, self.columns = path, columns
        self.done = {}
        if os.path.exists(path):
            with open(path, newline="") as f:
                for row in csv.DictReader(f):
                    if row.get("status") in DONE:
                        self.done[row["case"]] = row
        part = path + ".part"
        with open(part, "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=columns, extrasaction="ignore", restval="")
            w.writeheader()
            w.writerows(self.done.values())
        os.replace(part, path)
        self.file = open(path, "a", newline="")
        self.writer = csv.DictWriter(self.file, fieldnames=columns, extrasaction="ignore",
                                     restval="")

    def add(self, row):
        self.writer.writerow(row)
        self.file.flush()

    def close(self):
        self.file.close()


class Progress:
    """A one-line progress bar on stderr when it is a terminal."""

    def __init__(self, total, enabled):
        self.total, self.enabled, self.count, self.counts = total, enabled, 0, {}

    def add(self, status):
        self.count += 1
        self.counts[status] = self.counts.get(status, 0) + 1
        if not self.enabled:
            return
        width = 30
        filled = width * self.count // max(self.total, 1)
        tally = ", ".join(f"{n} {s}" for s, n in sorted(self.counts.items()))
        sys.stderr.write(f"\r[{'#' * filled}{'.' * (width - filled)}] {self.count}/{self.total}"
                         f"  {tally}\x1b[K")
        if self.count == self.total:
            sys.stderr.write("\n")
        sys.stderr.flush()


# ---- the sweep ------------------------------------------------------------------------------

def local_cluster(workers=None):
    """The default cluster: a worker process per core, one thread each, quiet."""
    import logging
    from distributed import LocalCluster
    package_parent = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    path = os.pathsep.join(p for p in (package_parent, os.environ.get("PYTHONPATH")) if p)
    return LocalCluster(n_workers=workers or len(os.sched_getaffinity(0)), threads_per_worker=1,
                        processes=True, dashboard_address=None, silence_logs=logging.ERROR,
                        env={"PYTHONPATH": path, "OMP_NUM_THREADS": "1"})


def _row_of_failure(future):
    from distributed import KilledWorker
    e = future.exception()
    status = "worker lost" if isinstance(e, KilledWorker) else "error"
    return {"status": status, "error": f"{type(e).__name__}: {e}"}


def _submit_all(client, settings, pending, out):
    futures = {}
    for cid, params in pending:
        folder = os.path.join(out, "cases", cid)
        f = client.submit(run_case, settings["kind"], settings, params, folder,
                          key=f"drape-case-{cid}-{uuid.uuid4().hex[:8]}", pure=False)
        futures[f] = (cid, params, folder)
    return futures


def _collect(futures, results, progress, on_row):
    from distributed import as_completed
    for future in as_completed(futures):
        cid, params, folder = futures[future]
        row = future.result() if future.status == "finished" else _row_of_failure(future)
        row = {"case": cid, **params, **row, "folder": folder}
        results.add(row)
        progress.add(row["status"])
        if on_row:
            on_row(row)


def sweep(path, out, scheduler=None, client=None, workers=None, progress=None, on_row=None):
    """Runs the sweep file's cases not yet done in out/results.csv; returns the status counts.

    client: a distributed.Client to use (else --scheduler's address, else a LocalCluster of
    `workers` processes); on_row(row) is called in this process as each case's row is written.
    """
    settings, cases = load(path)
    kind = settings["kind"]
    keyed = {case_id(kind, p): p for p in cases}
    names = list(dict.fromkeys(k for p in cases for k in p))
    columns = ["case", "status", *names, *FIGURES[kind], "seconds", "error", "folder"]
    os.makedirs(out, exist_ok=True)
    results = Results(os.path.join(out, "results.csv"), columns)
    pending = [(cid, p) for cid, p in keyed.items() if cid not in results.done]
    bar = Progress(len(pending), sys.stderr.isatty() if progress is None else progress)
    try:
        if pending:
            _with_client(client, scheduler, workers,
                         lambda c: _collect(_submit_all(c, settings, pending, out), results,
                                            bar, on_row))
    finally:
        results.close()
    return {"cases": len(keyed), "skipped": len(keyed) - len(pending), "ran": len(pending),
            "statuses": dict(bar.counts)}


def _with_client(client, scheduler, workers, work):
    from distributed import Client
    if client is not None:
        return work(client)
    if scheduler:
        with Client(scheduler) as c:
            return work(c)
    with local_cluster(workers) as cluster, Client(cluster) as c:
        return work(c)


def main(argv=None):
    p = argparse.ArgumentParser(prog="drape sweep",
                                description="run a sweep file's cases on Dask distributed")
    p.add_argument("sweep", help="the sweep file (TOML)")
    p.add_argument("--out", "-o", required=True, help="folder for results.csv and cases/")
    p.add_argument("--scheduler", help="a running scheduler, tcp://HOST:PORT (default: a "
                                       "LocalCluster on this machine)")
    p.add_argument("--workers", type=int, help="LocalCluster workers (default: the cores)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    a = p.parse_args(argv)
    if a.workers is not None and a.workers < 1:
        p.error("--workers must be 1 or more")
    try:
        s = sweep(a.sweep, a.out, scheduler=a.scheduler, workers=a.workers,
                  progress=False if a.no_progress else None)
    except SweepError as e:
        print(f"drape sweep: error: {e}", file=sys.stderr)
        return 2
    tally = ", ".join(f"{n} {k}" for k, n in sorted(s["statuses"].items())) or "nothing new"
    print(f"drape sweep: {s['cases']} cases, {s['skipped']} already done, {s['ran']} run: "
          f"{tally}; {os.path.join(a.out, 'results.csv')}")
    return 0


if __name__ == "__main__":
    # Through the package, so that the tasks' function is drape.sweep.run_case on the workers.
    from drape import sweep as _sweep
    sys.exit(_sweep.main())
