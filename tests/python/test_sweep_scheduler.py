# `drape sweep --scheduler` on a scheduler and a worker started by hand, as a user's cluster
# would be (`dask scheduler` / `dask worker`), through the CLI when CTest names it (DRAPE_CLI).
import csv
import os
import socket
import subprocess
import sys
import time

import pytest


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def wait_for_port(port, process, seconds=30):
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        if process.poll() is not None:
            pytest.fail(f"the scheduler exited: {process.returncode}")
        try:
            socket.create_connection(("127.0.0.1", port), timeout=0.2).close()
            return
        except OSError:
            time.sleep(0.1)
    pytest.fail("the scheduler did not listen")


@pytest.fixture
def cluster(tmp_path):
    port = free_port()
    address = f"tcp://127.0.0.1:{port}"
    env = {**os.environ, "OMP_NUM_THREADS": "1"}
    log = open(tmp_path / "cluster.log", "w")
    scheduler = subprocess.Popen(
        [sys.executable, "-m", "distributed.cli.dask_scheduler", "--host", "127.0.0.1",
         "--port", str(port), "--no-dashboard"], env=env, stdout=log, stderr=log)
    processes = [scheduler]
    try:
        wait_for_port(port, scheduler)
        processes.append(subprocess.Popen(
            [sys.executable, "-m", "distributed.cli.dask_worker", address, "--nworkers", "1",
             "--nthreads", "1", "--no-dashboard", "--host", "127.0.0.1"],
            env=env, stdout=log, stderr=log))
        yield address
    finally:
        for p in reversed(processes):
            p.terminate()
        for p in processes:
            try:
                p.wait(timeout=10)
            except subprocess.TimeoutExpired:
                p.kill()
        log.close()


def test_drape_sweep_on_a_scheduler_started_by_hand(tmp_path, cluster):
    path = tmp_path / "sweep.toml"
    path.write_text('[sweep]\nscene = "hanging"\nframes = 2\n'
                    '[fixed]\n"cloth.grid" = [5, 5]\n"simulation.substeps" = 20\n'
                    '[grid]\n"material.density" = [0.1, 0.2, 0.3]\n')
    out = tmp_path / "out"
    cli = os.environ.get("DRAPE_CLI")
    command = ([cli, "sweep"] if cli else [sys.executable, "-m", "drape.sweep"]) + [
        str(path), "--out", str(out), "--scheduler", cluster]
    done = subprocess.run(command, capture_output=True, text=True, timeout=60)
    assert done.returncode == 0, done.stderr
    assert "3 cases, 0 already done, 3 run: 3 ok" in done.stdout
    with open(out / "results.csv", newline="") as f:
        assert [r["status"] for r in csv.DictReader(f)] == ["ok"] * 3


def test_drape_sweep_reports_a_bad_file(tmp_path):
    path = tmp_path / "sweep.toml"
    path.write_text("[sweep]\nkind = \"walk\"\n[grid]\nx = [1]\n")
    cli = os.environ.get("DRAPE_CLI")
    command = ([cli, "sweep"] if cli else [sys.executable, "-m", "drape.sweep"]) + [
        str(path), "--out", str(tmp_path / "out")]
    done = subprocess.run(command, capture_output=True, text=True, timeout=60)
    assert done.returncode == 2
    assert f"{path}: [sweep] kind: run, drape or cantilever, not 'walk'" in done.stderr
