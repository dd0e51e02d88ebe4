# Sweeps on a 2-worker LocalCluster (one for the whole file): cases finish, failures are rows,
# a killed worker loses no case, a rerun does nothing new.
import csv
import os
import signal
import textwrap

import pytest

from drape import sweep

TINY = '"cloth.grid" = [6, 6]\n"simulation.substeps" = 20\n'


@pytest.fixture(scope="module")
def client():
    from distributed import Client
    with sweep.local_cluster(2) as cluster, Client(cluster) as c:
        yield c


def write(tmp_path, text):
    path = tmp_path / "sweep.toml"
    path.write_text(textwrap.dedent(text))
    return str(path)


def rows(out):
    with open(os.path.join(out, "results.csv"), newline="") as f:
        return list(csv.DictReader(f))


def test_a_grid_of_eight_cases_finishes_and_a_rerun_does_nothing(tmp_path, client):
    path = write(tmp_path, f"""
        [sweep]
        scene = "hanging"
        frames = 3
        [fixed]
        {TINY}
        [grid]
        "material.density" = [0.1, 0.2]
        "material.damping" = [0.005, 0.01]
        "simulation.solver" = ["symplectic-euler", "xpbd"]
        """)
    out = str(tmp_path / "out")
    s = sweep.sweep(path, out, client=client, progress=False)
    assert s == {"cases": 8, "skipped": 0, "ran": 8, "statuses": {"ok": 8}}
    got = rows(out)
    assert len(got) == 8 and {r["status"] for r in got} == {"ok"}
    assert {(r["material.density"], r["simulation.solver"]) for r in got} == {
        (d, s) for d in ("0.1", "0.2") for s in ("symplectic-euler", "xpbd")}
    for r in got:
        assert float(r["max_strain"]) > 0.0 and int(r["frames"]) == 3
        assert float(r["ms_per_frame"]) > 0.0 and r["penetrations"] == "0"
        assert os.path.exists(os.path.join(r["folder"], "stats.csv"))
    before = open(os.path.join(out, "results.csv")).read()
    again = sweep.sweep(path, out, client=client, progress=False)
    assert again["ran"] == 0 and again["skipped"] == 8
    assert open(os.path.join(out, "results.csv")).read() == before


def test_a_blow_up_and_a_bad_input_are_rows(tmp_path, client):
    path = write(tmp_path, f"""
        [sweep]
        scene = "hanging"
        frames = 100
        [fixed]
        {TINY}
        [[case]]
        "simulation.solver" = "xpbd"
        frames = 3
        [[case]]
        "cloth.grid" = [20, 20]
        "simulation.substeps" = 1
        [[case]]
        "material.density" = -1.0
        """)
    out = str(tmp_path / "out")
    s = sweep.sweep(path, out, client=client, progress=False)
    assert s["statuses"] == {"ok": 1, "blew up": 1, "bad input": 1}
    by_status = {r["status"]: r for r in rows(out)}
    assert "frame" in by_status["blew up"]["error"]
    assert "material.density" in by_status["bad input"]["error"]


def test_a_killed_worker_loses_no_case(tmp_path, client):
    path = write(tmp_path, f"""
        [sweep]
        scene = "hanging"
        frames = 40
        [fixed]
        "cloth.grid" = [12, 12]
        [grid]
        "material.density" = [0.1, 0.15, 0.2, 0.25, 0.3, 0.35]
        """)
    out = str(tmp_path / "out")
    killed = []

    def kill_a_busy_worker(row):
        if killed:
            return
        busy = [w for w, keys in client.processing().items() if keys]
        if busy:
            pid = client.run(os.getpid, workers=[busy[0]])[busy[0]]
            os.kill(pid, signal.SIGKILL)
            killed.append(busy[0])

    s = sweep.sweep(path, out, client=client, progress=False, on_row=kill_a_busy_worker)
    assert killed, "no worker was busy after the first case"
    assert s["statuses"] == {"ok": 6}
    assert len(rows(out)) == 6
    assert killed[0] not in client.scheduler_info()["workers"]


def test_random_samples_are_seeded_and_lab_cases_give_dc(tmp_path, client):
    path = write(tmp_path, """
        [sweep]
        kind = "drape"
        material = "default"
        samples = 2
        seed = 7
        [fixed]
        edge = 0.03
        [random]
        "material.density" = {min = 0.1, max = 0.3}
        "material.bend_warp" = {min = 1e-6, max = 1e-4, log = true}
        """)
    _, cases = sweep.load(path)
    assert cases == sweep.load(path)[1] and len(cases) == 2
    assert all(1e-6 <= c["material.bend_warp"] <= 1e-4 for c in cases)
    out = str(tmp_path / "out")
    s = sweep.sweep(path, out, client=client, progress=False)
    assert s["statuses"] == {"ok": 2}
    for r in rows(out):
        assert 0.0 < float(r["dc"]) < 1.0 and int(r["nodes"]) >= 0


def test_a_bad_sweep_file_says_where(tmp_path):
    path = write(tmp_path, """
        [sweep]
        kind = "run"
        [grid]
        "material.density" = 0.1
        """)
    with pytest.raises(sweep.SweepError, match=r"\[grid\] material.density: a non-empty list"):
        sweep.load(path)


def test_a_case_whose_workers_keep_dying_is_worker_lost():
    from types import SimpleNamespace

    from distributed import KilledWorker

    class Died:
        def exception(self):
            return KilledWorker("drape-case-x", SimpleNamespace(address="tcp://127.0.0.1:1"), 3)

    assert sweep._row_of_failure(Died())["status"] == "worker lost"
