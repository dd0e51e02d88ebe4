#!/usr/bin/env python3
"""A mutation fuzzer for sweep files: the reader and validator of python/drape/sweep.py.

Sweeps are parsed in Python, out of libFuzzer's reach, so this does its job in a few lines:
mutate the seed corpus (fuzz/corpus/sweep/, and examples/*.toml that have a [sweep] table)
with byte flips, dictionary tokens, deletions, duplicated lines and splices; write each input
to a scratch folder beside a scene file; call load(path), then case_id on its first cases. Only
SweepError may leave them: anything else, or an input that takes over 10 s, fails the run and
the input is kept as ARTIFACTS/sweep-crash-SHA1 (or sweep-timeout-SHA1). Inputs that give a new
outcome (another error message, another number of cases) join the corpus for later mutations.

The same seed gives the same inputs in the same order; SECONDS only decides how many of them
run (--runs N: exactly N). sweep.py is loaded from its file, so the extension need not be built.

    scripts/fuzz-sweep.py SECONDS [--seed N] [--runs N] [--artifacts DIR] [--work DIR]
    scripts/fuzz-sweep.py --replay FILE...
"""

import argparse
import glob
import hashlib
import importlib.util
import os
import random
import re
import signal
import sys
import tempfile
import time
import traceback

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
TIMEOUT = 10  # s per input
MAX_LEN = 4096  # bytes: the largest seed is under 1 KB
CASE_IDS = 200  # case_id on at most this many of an input's cases

TOKENS = [b"[sweep]\n", b"[fixed]\n", b"[grid]\n", b"[[case]]\n", b"[random]\n", b"kind = ",
          b'"run"', b'"drape"', b'"cantilever"', b"scene = ", b"frames = ", b"material = ",
          b"samples = ", b"seed = ", b"threads = ", b"{min = 1, max = 2, log = true}",
          b"{min = 0.1, max = 1e308}", b"integer = true", b"[]", b"[1, 2]", b"{}", b'""',
          b"nan", b"inf", b"-inf", b"-1", b"0", b"1e308", b"9223372036854775807", b"true",
          b"1979-05-27T07:32:00Z", b'"sheet.toml"', b'"../sheet.toml"', b'"\\u0000"',
          b'"material.density" = [0.1, 0.2]', b"edge = 0.03", b"segments = 4",
          b'direction = ["warp"]', b"=", b'"', b"'", b"[", b"]", b"{", b"}", b",", b".", b"\n",
          b"#", b"\xff", b"\xc3", b"\x00"]


def load_sweep_module():
    spec = importlib.util.spec_from_file_location(
        "drape_sweep_fuzzed", os.path.join(ROOT, "python", "drape", "sweep.py"))
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def seeds():
    files = sorted(glob.glob(os.path.join(ROOT, "fuzz", "corpus", "sweep", "*")))
    for path in sorted(glob.glob(os.path.join(ROOT, "examples", "*.toml"))):
        with open(path, "rb") as f:
            if b"[sweep]" in f.read():
                files.append(path)
    out = []
    for path in files:
        with open(path, "rb") as f:
            out.append(f.read()[:MAX_LEN])
    return out


def mutate(data, corpus, rng):
    """One to four random edits of data (bytes)."""
    data = bytearray(data)
    for _ in range(rng.randint(1, 4)):
        op = rng.randrange(7)
        at = rng.randint(0, len(data))
        if op == 0 and data:  # flip a bit
            i = rng.randrange(len(data))
            data[i] ^= 1 << rng.randrange(8)
        elif op == 1:  # a dictionary token
            data[at:at] = rng.choice(TOKENS)
        elif op == 2 and data:  # delete a range
            data[at:at + rng.randint(1, 16)] = b""
        elif op == 3:  # duplicate or drop a line
            lines = bytes(data).split(b"\n")
            i = rng.randrange(len(lines))
            if rng.random() < 0.5:
                lines.insert(i, lines[i])
            else:
                del lines[i]
            data = bytearray(b"\n".join(lines))
        elif op == 4:  # splice another input's tail
            other = rng.choice(corpus)
            data = data[:at] + other[rng.randint(0, len(other)):]
        elif op == 5 and data:  # an interesting byte
            data[rng.randrange(len(data))] = rng.choice(b"\x00\x7f\xff\"'[]{}=.,\n0-")
        elif op == 6:  # a number made large, negative or odd
            text = bytes(data)
            numbers = list(re.finditer(rb"-?\d+(\.\d+)?(e-?\d+)?", text))
            if numbers:
                m = rng.choice(numbers)
                data = bytearray(text[:m.start()] + rng.choice(
                    [b"0", b"-1", b"1e308", b"nan", b"100000", b"3.5", b"1e-320"]) + text[m.end():])
    return bytes(data[:MAX_LEN])


class Hang(Exception):
    pass


def on_alarm(signum, frame):
    raise Hang()


def outcome(sweep, path, data):
    """What the input does: 'ok N' or the error's message with its numbers left out. Raises
    whatever is not a SweepError."""
    with open(path, "wb") as f:
        f.write(data)
    try:
        settings, cases = sweep.load(path)
        for case in cases[:CASE_IDS]:
            sweep.case_id(settings, case)
        return f"ok {settings['kind']} {min(len(cases), 10)}"
    except sweep.SweepError as e:
        return re.sub(r"\d+", "N", str(e).replace(path, "FILE"))[:120]


def keep(artifacts, kind, data):
    os.makedirs(artifacts, exist_ok=True)
    name = os.path.join(artifacts, f"sweep-{kind}-{hashlib.sha1(data).hexdigest()}")
    with open(name, "wb") as f:
        f.write(data)
    return name


def run_one(sweep, path, data, artifacts):
    """The input's outcome, or None after keeping it as a failing artifact."""
    signal.alarm(TIMEOUT)
    try:
        return outcome(sweep, path, data)
    except Hang:
        print(f"fuzz-sweep: an input took over {TIMEOUT} s: {keep(artifacts, 'timeout', data)}")
    except Exception:  # noqa: BLE001  (anything but SweepError is the failure looked for)
        traceback.print_exc()
        print(f"fuzz-sweep: not a SweepError: {keep(artifacts, 'crash', data)}")
    finally:
        signal.alarm(0)
    return None


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("seconds", type=float, nargs="?", default=60.0)
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--runs", type=int, help="exactly this many mutated inputs (no time limit)")
    p.add_argument("--artifacts", default=os.path.join(ROOT, "build-fuzz", "fuzz-artifacts"))
    p.add_argument("--work", help="scratch folder (default: a temporary one)")
    p.add_argument("--replay", nargs="+", metavar="FILE", help="run these inputs only")
    a = p.parse_args(argv)
    sweep = load_sweep_module()
    signal.signal(signal.SIGALRM, on_alarm)
    with tempfile.TemporaryDirectory(dir=a.work) as work:
        # A scene beside the sweep file, so that relative scene names resolve to a file.
        with open(os.path.join(ROOT, "scenes", "hanging.toml"), "rb") as f, \
                open(os.path.join(work, "sheet.toml"), "wb") as g:
            g.write(f.read())
        path = os.path.join(work, "sweep.toml")
        if a.replay:
            failed = 0
            for name in a.replay:
                with open(name, "rb") as f:
                    result = run_one(sweep, path, f.read(), a.artifacts)
                print(f"{name}: {result}")
                failed += result is None
            return 1 if failed else 0
        corpus = seeds()
        seen = set()
        for data in corpus:
            result = run_one(sweep, path, data, a.artifacts)
            if result is None:
                return 1
            seen.add(result)
        rng = random.Random(a.seed)
        end = time.monotonic() + a.seconds
        runs = 0
        while (runs < a.runs) if a.runs is not None else (time.monotonic() < end):
            data = mutate(rng.choice(corpus), corpus, rng)
            runs += 1
            result = run_one(sweep, path, data, a.artifacts)
            if result is None:
                print(f"fuzz-sweep: FAILED after {runs} runs (seed {a.seed})")
                return 1
            if result not in seen and len(corpus) < 2000:
                seen.add(result)
                corpus.append(data)
        print(f"fuzz-sweep: {runs} runs (seed {a.seed}), corpus {len(corpus)} inputs, "
              f"{len(seen)} outcomes: only SweepError")
    return 0


if __name__ == "__main__":
    sys.exit(main())
