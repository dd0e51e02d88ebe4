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

A case's id is a hash of everything that sets its result: the kind, its parameters, the
[sweep] settings it uses (scene, frames, material, threads) and a scene file's contents; a
scene, in [sweep] or as a parameter, is found relative to the sweep file. One sweep at a time
writes to a folder (DIR/.lock), and a folder belongs to the sweep file that first wrote it
(DIR/sweep.json): another file is refused. Rows of earlier cases that the file no longer makes
(edited parameters or settings) move from results.csv to DIR/earlier.csv, every column kept.
"""

import argparse
import contextlib
import csv
import fcntl
import hashlib
import io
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


MAX_CASES = 100_000  # a sweep file that makes more is refused (a mistyped grid)
SETTINGS = {"kind": str, "scene": str, "frames": int, "material": str, "samples": int,
            "seed": int, "threads": int}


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


def _table(doc, name, where):
    value = doc.get(name, {})
    if not isinstance(value, dict):
        raise SweepError(f"{where}: [{name}] is a table, not {_what(value)}")
    return value


def _what(value):
    return f"{type(value).__name__} {value!r}"[:80]


def _too_many(where, count):
    if count > MAX_CASES:
        raise SweepError(f"{where}: {count} cases; a sweep file makes at most {MAX_CASES}")


def _expand(doc, where):
    modes = [m for m in ("grid", "case", "random") if m in doc]
    if len(modes) != 1:
        raise SweepError(f"{where}: give exactly one of [grid], [[case]] or [random] "
                         f"(found {', '.join(modes) or 'none'})")
    fixed = _flatten(_table(doc, "fixed", where))
    if modes == ["grid"]:
        grid = _flatten(_table(doc, "grid", where))
        for k, v in grid.items():
            if not isinstance(v, list) or not v:
                raise SweepError(f"{where}: [grid] {k}: a non-empty list of values")
        _too_many(f"{where}: [grid]", math.prod(len(v) for v in grid.values()))
        combos = itertools.product(*grid.values())
        return [{**fixed, **dict(zip(grid.keys(), c))} for c in combos]
    if modes == ["case"]:
        cases = doc["case"]
        if not isinstance(cases, list) or not all(isinstance(c, dict) for c in cases):
            raise SweepError(f"{where}: [[case]] is an array of tables")
        return [{**fixed, **_flatten(c)} for c in cases]
    sweep = doc["sweep"]
    samples, seed = sweep.get("samples"), sweep.get("seed", 0)
    if samples is None:
        raise SweepError(f"{where}: [random] needs [sweep] samples = N (N >= 1)")
    _too_many(f"{where}: [sweep] samples", samples)
    rng = random.Random(seed)
    _table(doc, "random", where)
    ranges = _flatten(doc["random"], leaf=lambda v: "min" in v or "max" in v)
    return [{**fixed, **{k: _sample(f"{where}: [random] {k}", s, rng) for k, s in ranges.items()}}
            for _ in range(samples)]


def _read_text(path, what="the sweep file"):
    """A file's text; a file that cannot be read or is not UTF-8 is a SweepError."""
    try:
        with open(path, "rb") as f:
            data = f.read()
    except IsADirectoryError:
        raise SweepError(f"{path}: {what} is a folder, not a file") from None
    except OSError as e:
        raise SweepError(f"{path}: cannot read {what}: {e.strerror}") from None
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as e:
        line = data[:e.start].count(b"\n") + 1
        raise SweepError(f"{path}:{line}: {what} is not UTF-8 text (byte {data[e.start]:#04x} "
                         f"at offset {e.start})") from None


def _check_settings(sweep, path):
    unknown = set(sweep) - set(SETTINGS)
    if unknown:
        raise SweepError(f"{path}: [sweep] unknown key {sorted(unknown)[0]!r}")
    for k, v in sweep.items():
        kind = SETTINGS[k]
        if not isinstance(v, kind) or isinstance(v, bool):
            raise SweepError(f"{path}: [sweep] {k}: a {'whole number' if kind is int else 'string'}"
                             f", not {_what(v)}")
        if k in ("frames", "samples", "threads") and v < 1:
            raise SweepError(f"{path}: [sweep] {k}: 1 or more, not {v}")
    if sweep.get("kind", "run") not in KINDS:
        raise SweepError(f"{path}: [sweep] kind: run, drape or cantilever, not {sweep['kind']!r}")


def scene_path(base, scene):
    """A run's scene: the file `scene` relative to the sweep file's folder if there is one,
    else the name as given (a built-in scene, or a path the loader reports as missing)."""
    here = os.path.join(base, str(scene))
    return here if os.path.isfile(here) else scene


def load(path):
    """The sweep file as (settings, cases): settings from [sweep] (with its defaults, and
    `base`, the sweep file's folder), cases a list of dicts of parameters as written."""
    try:
        doc = tomllib.loads(_read_text(path))
    except tomllib.TOMLDecodeError as e:
        raise SweepError(f"{path}: {e}") from None
    if "sweep" in doc and not isinstance(doc["sweep"], dict):
        raise SweepError(f"{path}: [sweep] is a table, not {_what(doc['sweep'])}")
    sweep = dict(doc.setdefault("sweep", {}))
    _check_settings(sweep, path)
    sweep.setdefault("kind", "run")
    sweep["base"] = os.path.dirname(os.path.abspath(path))
    sweep["scene"] = scene_path(sweep["base"], sweep.get("scene", "drape"))
    sweep.setdefault("frames", 60)
    sweep.setdefault("material", "default")
    sweep.setdefault("threads", 1)
    return sweep, _expand(doc, path)


def _file_digest(path):
    try:
        with open(path, "rb") as f:
            return hashlib.sha1(f.read()).hexdigest()
    except OSError:
        return None  # the case's row will say why it cannot be read


def case_id(settings, params):
    """The id of a case: a hash of the options and overrides it runs with (its parameters and
    the [sweep] settings it uses) and of its scene file's contents, if it has one; the same
    case in another folder, or a moved sweep, keeps its id."""
    kind = settings["kind"]
    options, overrides = _split(kind, settings, params)
    if "scene" in options and os.path.isfile(str(options["scene"])):
        options["scene"] = {"file": _file_digest(options["scene"])}
    text = json.dumps([kind, options, overrides], sort_keys=True, default=str)
    return hashlib.sha1(text.encode()).hexdigest()[:12]


# ---- one case, on a worker ------------------------------------------------------------------

def _split(kind, settings, params):
    """The case's test options (from [sweep], then its parameters) and its scene overrides."""
    options = {k: settings[k] for k in KINDS[kind] if k in settings}
    overrides = {"simulation.threads": settings["threads"]}
    for k, v in params.items():
        (options if k in KINDS[kind] else overrides)[k] = v
    if kind == "run" and "scene" in params:  # relative to the sweep file, as [sweep] scene
        options["scene"] = scene_path(settings.get("base", "."), params["scene"])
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

def _read_rows(path):
    """(header, rows) of a results file, ([], []) if there is none."""
    if not os.path.lexists(path):
        return [], []
    text = _read_text(path, "the results file")
    try:
        reader = csv.DictReader(io.StringIO(text, newline=""))
        rows = list(reader)
        header = list(reader.fieldnames or [])
    except csv.Error as e:
        raise SweepError(f"{path}: not a results file: {e}") from None
    if rows and not {"case", "status"} <= set(header):
        raise SweepError(f"{path}: not a sweep's results file (no case or status column); "
                         "move it away to start again")
    return header, rows


def _write_rows(path, columns, rows):
    part = path + ".part"
    with open(part, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=columns, extrasaction="ignore", restval="")
        w.writeheader()
        w.writerows(rows)
    os.replace(part, path)


class Results:
    """DIR/results.csv: the rows kept from an earlier run, then one appended per finished case.

    The rows kept are the done ones (DONE) of the sweep's cases (`keys`), from results.csv or
    earlier.csv; the done rows of other cases (made before the sweep file was edited) go to
    DIR/earlier.csv, with the columns they had, so that no row or column is lost.
    """

    def __init__(self, out, columns, keys):
        self.path, self.columns = os.path.join(out, "results.csv"), columns
        earlier_path = os.path.join(out, "earlier.csv")
        done, earlier_columns = {}, []
        for path in (earlier_path, self.path):  # results.csv's row wins
            header, rows = _read_rows(path)
            earlier_columns += [c for c in header if c not in earlier_columns]
            done.update((r["case"], r) for r in rows if r.get("status") in DONE)
        self.done = {k: r for k, r in done.items() if k in keys}
        earlier = [r for k, r in done.items() if k not in keys]
        if earlier:
            _write_rows(earlier_path, earlier_columns, earlier)
        elif os.path.exists(earlier_path):
            os.remove(earlier_path)
        self.earlier = len(earlier)
        _write_rows(self.path, columns, self.done.values())
        self.file = open(self.path, "a", newline="")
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


def _make_folder(out):
    try:
        os.makedirs(out, exist_ok=True)
    except OSError as e:
        raise SweepError(f"--out {out}: cannot make the folder: "
                         f"{e.strerror or e}") from None
    if not os.access(out, os.W_OK | os.X_OK):
        raise SweepError(f"--out {out}: the folder is not writable")


@contextlib.contextmanager
def _folder_lock(out, path):
    """Holds DIR/.lock (flock) while a sweep writes to DIR; a second sweep is refused."""
    lock = os.path.join(out, ".lock")
    try:
        f = open(lock, "a+")
    except OSError as e:
        raise SweepError(f"--out {out}: cannot open {lock}: {e.strerror}") from None
    try:
        try:
            fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            f.seek(0)
            holder = f.read().strip() or "another process"
            raise SweepError(f"--out {out}: another sweep is writing to this folder ({holder}); "
                             "wait for it to finish, or sweep into another folder") from None
        f.truncate(0)
        f.write(f"pid {os.getpid()}, {os.path.abspath(path)}\n")
        f.flush()
        yield
    finally:
        f.close()  # lets the lock go


def _claim_folder(out, path, kind):
    """DIR/sweep.json names the sweep file whose results DIR holds; another file is refused."""
    record = os.path.join(out, "sweep.json")
    mine = os.path.realpath(path)
    if os.path.lexists(record):
        try:
            owner = json.loads(_read_text(record, "the folder's record"))["sweep"]
        except (ValueError, KeyError, TypeError):
            raise SweepError(f"{record}: not a sweep folder's record; move it away") from None
        if owner != mine:
            raise SweepError(f"--out {out}: the folder holds the results of {owner}, not of "
                             f"{mine}; sweep into another folder (or remove {out} to start "
                             "again)")
        return
    with open(record, "w") as f:
        json.dump({"sweep": mine, "kind": kind}, f, indent=1)
        f.write("\n")


def sweep(path, out, scheduler=None, client=None, workers=None, progress=None, on_row=None):
    """Runs the sweep file's cases not yet done in out/results.csv; returns the status counts.

    client: a distributed.Client to use (else --scheduler's address, else a LocalCluster of
    `workers` processes); on_row(row) is called in this process as each case's row is written.
    """
    settings, cases = load(path)
    kind = settings["kind"]
    keyed = {case_id(settings, p): p for p in cases}
    names = list(dict.fromkeys(k for p in cases for k in p))
    columns = ["case", "status", *names, *FIGURES[kind], "seconds", "error", "folder"]
    _make_folder(out)
    with _folder_lock(out, path):
        _claim_folder(out, path, kind)
        results = Results(out, columns, keyed)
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
            "earlier": results.earlier, "statuses": dict(bar.counts)}


def _connect(scheduler):
    """A Client of the scheduler at `scheduler`; an address that is wrong or does not answer
    is a SweepError (checked first for TCP, so that no half-made Client is left behind)."""
    import socket

    from distributed import Client
    from distributed.comm import parse_address
    from distributed.comm.addressing import parse_host_port
    try:
        scheme, where = parse_address(scheduler)
        if scheme in ("tcp", "tls"):
            socket.create_connection(parse_host_port(where), timeout=10).close()
        return Client(scheduler, timeout="30s")
    except (OSError, ValueError, TypeError) as e:
        raise SweepError(f"--scheduler {scheduler}: cannot connect: {e}") from None


def _with_client(client, scheduler, workers, work):
    from distributed import Client
    if client is not None:
        return work(client)
    if scheduler:
        with _connect(scheduler) as c:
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
    except OSError as e:  # writing the results: a full disk, a folder removed meanwhile
        print(f"drape sweep: error: {e}", file=sys.stderr)
        return 3
    except KeyboardInterrupt:
        print("drape sweep: interrupted; the rows written so far are kept (run it again to go "
              "on)", file=sys.stderr)
        return 130
    tally = ", ".join(f"{n} {k}" for k, n in sorted(s["statuses"].items())) or "nothing new"
    earlier = (f" ({s['earlier']} rows of earlier cases in "
               f"{os.path.join(a.out, 'earlier.csv')})" if s["earlier"] else "")
    print(f"drape sweep: {s['cases']} cases, {s['skipped']} already done, {s['ran']} run: "
          f"{tally}; {os.path.join(a.out, 'results.csv')}{earlier}")
    return 0


if __name__ == "__main__":
    # Through the package, so that the tasks' function is drape.sweep.run_case on the workers.
    from drape import sweep as _sweep
    sys.exit(_sweep.main())
