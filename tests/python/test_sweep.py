# Sweeps on a 2-worker LocalCluster (one for the whole file): cases finish, failures are rows,
# a killed worker loses no case, a rerun does nothing new.
import csv
import os
import signal
import re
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
    assert s == {"cases": 8, "skipped": 0, "ran": 8, "earlier": 0, "statuses": {"ok": 8}}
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


RUN_GRID = f"""
    [sweep]
    scene = "hanging"
    frames = 2
    [fixed]
    {TINY}
    [grid]
    "material.density" = [0.1, 0.2]
    """


def test_a_second_sweep_into_a_busy_folder_is_refused(tmp_path, client):
    import threading
    path, out = write(tmp_path, RUN_GRID), str(tmp_path / "out")
    first_row, go_on, done = threading.Event(), threading.Event(), []

    def hold(row):  # the first sweep waits here, with the folder locked
        first_row.set()
        go_on.wait(60)

    first = threading.Thread(target=lambda: done.append(
        sweep.sweep(path, out, client=client, progress=False, on_row=hold)))
    first.start()
    try:
        assert first_row.wait(60)
        with pytest.raises(sweep.SweepError, match=r"another sweep is writing to this folder "
                                                   rf"\(pid {os.getpid()}, .*sweep.toml\)"):
            sweep.sweep(path, out, client=client, progress=False)
    finally:
        go_on.set()
        first.join()
    assert done[0]["statuses"] == {"ok": 2} and len(rows(out)) == 2
    assert sweep.sweep(path, out, client=client, progress=False)["skipped"] == 2


def test_another_sweep_file_into_a_folder_with_results_is_refused(tmp_path, client):
    a = write(tmp_path, RUN_GRID)
    (tmp_path / "b").mkdir()
    b = write(tmp_path / "b", RUN_GRID.replace("0.2]", "0.3]"))
    out = str(tmp_path / "out")
    sweep.sweep(a, out, client=client, progress=False)
    before = open(os.path.join(out, "results.csv")).read()
    with pytest.raises(sweep.SweepError, match=rf"holds the results of {a}, not of {b}"):
        sweep.sweep(b, out, client=client, progress=False)
    assert open(os.path.join(out, "results.csv")).read() == before


def test_an_edited_sweep_keeps_every_earlier_row_and_column(tmp_path, client):
    path, out = write(tmp_path, RUN_GRID), str(tmp_path / "out")
    sweep.sweep(path, out, client=client, progress=False)
    first = {r["case"]: r for r in rows(out)}
    write(tmp_path, RUN_GRID.replace('"material.density" = [0.1, 0.2]',
                                     '"material.damping" = [0.01]'))
    s = sweep.sweep(path, out, client=client, progress=False)
    assert s["ran"] == 1 and s["earlier"] == 2
    assert [r["material.damping"] for r in rows(out)] == ["0.01"]
    with open(os.path.join(out, "earlier.csv"), newline="") as f:
        earlier = {r["case"]: r for r in csv.DictReader(f)}
    assert earlier == first  # every column, material.density included
    write(tmp_path, RUN_GRID)  # back: the first cases are done again, from earlier.csv
    s = sweep.sweep(path, out, client=client, progress=False)
    assert s["ran"] == 0 and s["skipped"] == 2 and s["earlier"] == 1


def test_case_ids_follow_the_sweep_settings_and_the_scene_file(tmp_path, client):
    scene = tmp_path / "sheet.toml"
    scene.write_text(open("scenes/hanging.toml").read())
    path = write(tmp_path, RUN_GRID.replace('"hanging"', '"sheet.toml"'))
    settings, cases = sweep.load(path)
    ids = {sweep.case_id(settings, c) for c in cases}
    for key, value in (("frames", 3), ("threads", 2), ("scene", "hanging"), ("kind", "drape")):
        changed = dict(settings, **{key: value})
        assert not ids & {sweep.case_id(changed, c) for c in cases}, key
    # A run does not use [sweep] material; the lab's tests do.
    assert ids == {sweep.case_id(dict(settings, material="denim"), c) for c in cases}
    lab = dict(settings, kind="drape")
    assert sweep.case_id(lab, cases[0]) != sweep.case_id(dict(lab, material="denim"), cases[0])
    scene.write_text(open("scenes/hanging.toml").read().replace("drag = 0.3", "drag = 0.4"))
    assert not ids & {sweep.case_id(settings, c) for c in cases}, "the scene file's contents"
    # Through the sweep: a rerun after editing [sweep] frames runs the cases again.
    out = str(tmp_path / "out")
    assert sweep.sweep(path, out, client=client, progress=False)["ran"] == 2
    write(tmp_path, RUN_GRID.replace('"hanging"', '"sheet.toml"').replace("frames = 2",
                                                                          "frames = 3"))
    s = sweep.sweep(path, out, client=client, progress=False)
    assert s["ran"] == 2 and {r["frames"] for r in rows(out)} == {"3"}


def test_a_scene_parameter_is_found_next_to_the_sweep_file(tmp_path, client, monkeypatch):
    sub = tmp_path / "study"
    sub.mkdir()
    (sub / "sheet.toml").write_text(open("scenes/hanging.toml").read())
    path = write(sub, f"""
        [sweep]
        frames = 2
        [fixed]
        {TINY}
        [[case]]
        scene = "sheet.toml"
        [[case]]
        scene = "hanging"
        """)
    monkeypatch.chdir(tmp_path)  # not the sweep file's folder
    out = str(tmp_path / "out")
    s = sweep.sweep(path, out, client=client, progress=False)
    assert s["statuses"] == {"ok": 2}, rows(out)


def drape_sweep(*args):
    import subprocess
    import sys
    cli = os.environ.get("DRAPE_CLI")
    command = ([cli, "sweep"] if cli else [sys.executable, "-m", "drape.sweep"]) + list(args)
    return subprocess.run(command, capture_output=True, text=True, timeout=120)


def test_the_cli_says_what_is_wrong_with_its_files_and_options(tmp_path):
    path = write(tmp_path, RUN_GRID)
    a_file = tmp_path / "a-file"
    a_file.write_text("x")
    latin1 = tmp_path / "latin1.toml"
    latin1.write_bytes(b'[sweep]\nscene = "caf\xe9"\n[grid]\nx = [1]\n')
    folder_results = tmp_path / "folder-results"
    (folder_results / "results.csv").mkdir(parents=True)
    bad_results = tmp_path / "bad-results"
    bad_results.mkdir()
    (bad_results / "results.csv").write_bytes(b"case,status\n\xff\xfe,ok\n")
    for args, message in (
            ([path, "--out", str(a_file / "out")], "--out .*: cannot make the folder: Not a "
                                                   "directory"),
            ([path, "--out", str(a_file)], "--out .*: cannot make the folder: File exists"),
            ([path, "--out", str(tmp_path / "o1"), "--scheduler", "nonsense"],
             "--scheduler nonsense: cannot connect: missing port number"),
            ([path, "--out", str(tmp_path / "o2"), "--scheduler", "tcp://127.0.0.1:1"],
             "--scheduler tcp://127.0.0.1:1: cannot connect: .*refused"),
            ([path, "--out", str(tmp_path / "o3"), "--scheduler", "bogus://x:1"],
             "--scheduler bogus://x:1: cannot connect: unknown address scheme"),
            ([str(latin1), "--out", str(tmp_path / "o4")],
             r"latin1.toml:2: the sweep file is not UTF-8 text \(byte 0xe9"),
            ([str(tmp_path), "--out", str(tmp_path / "o5")], "the sweep file is a folder"),
            ([path, "--out", str(folder_results)], "results.csv: the results file is a folder"),
            ([path, "--out", str(bad_results)], "results.csv:2: the results file is not UTF-8")):
        done = drape_sweep(*args)
        assert done.returncode == 2, (args, done.stderr)
        assert "Traceback" not in done.stderr and "Exception" not in done.stderr, done.stderr
        assert re.search(f"^drape sweep: error: .*{message}", done.stderr), (args, done.stderr)


def test_a_lab_case_out_of_range_is_a_bad_input_row(tmp_path):
    path = write(tmp_path, """
        [sweep]
        kind = "drape"
        [[case]]
        specimen = 0.1
        """)
    settings, cases = sweep.load(path)
    row = sweep.run_case("drape", settings, cases[0], str(tmp_path / "case"))
    assert row["status"] == "bad input"
    assert "specimen must be larger than the disk" in row["error"]
