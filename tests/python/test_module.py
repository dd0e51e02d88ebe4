# drape.Simulation, the lab and the libraries from Python.
import threading

import numpy as np
import pytest

import drape

TINY = {"cloth.grid": [6, 6], "simulation.substeps": 20}
STATS_COLUMNS = ("frame,time,kinetic,potential,elastic,total,max_strain,broken_springs,pieces,"
                 "collider_penetrations,self_intersections,cg_iterations,cg_residual,step_ms")


def test_the_readme_line_runs_hanging():
    s = drape.Simulation("hanging")
    s.run(10)
    assert s.positions.shape == (70 * 70, 3)
    assert s.frame == 10
    assert s.time == pytest.approx(10 / 60)


def test_positions_are_one_read_only_array_that_follows_the_state():
    s = drape.Simulation("hanging", overrides=TINY)
    a = s.positions
    assert a is s.positions and np.shares_memory(a, s.positions)
    assert a.dtype == np.float64 and a.shape == (36, 3)
    assert not a.flags.writeable and a.base is not None
    with pytest.raises(ValueError):
        a[0, 0] = 1.0
    before = a.copy()
    s.step()
    assert not np.array_equal(before, a)  # the same array, refreshed by the step
    assert np.array_equal(a, s.positions)
    assert a[:, 1].mean() < before[:, 1].mean()  # falling


def test_written_velocities_are_taken_at_the_next_step():
    still, pushed = (drape.Simulation("hanging", overrides=TINY) for _ in range(2))
    v = pushed.velocities
    assert v.flags.writeable and v.shape == (36, 3)
    v[:, 0] = 1.0  # m/s along x
    still.step(), pushed.step()
    dx = pushed.positions[:, 0].mean() - still.positions[:, 0].mean()
    assert dx > 0.005


def test_run_gives_the_bits_of_steps_and_of_a_callback_run():
    a, b, c = (drape.Simulation("hanging", overrides=TINY) for _ in range(3))
    a.run(6)
    for _ in range(6):
        b.step()
    c.run(6, callback=lambda sim: None)
    assert np.array_equal(a.positions, b.positions) and np.array_equal(a.positions, c.positions)
    assert np.array_equal(a.velocities, b.velocities)
    assert a.positions[:, 1].min() < a.rest_positions[:, 1].min() - 0.01  # it fell


def test_a_callback_can_push_the_cloth():
    still, pushed = (drape.Simulation("hanging", overrides=TINY) for _ in range(2))

    def push(sim):
        if sim.frame == 2:
            sim.velocities[:, 0] += 1.0

    still.run(4), pushed.run(4, callback=push)
    assert pushed.positions[:, 0].mean() - still.positions[:, 0].mean() > 0.005


def test_rest_positions_and_triangles():
    s = drape.Simulation("hanging", overrides=TINY)
    rest, tri = s.rest_positions, s.triangles
    assert rest.shape == (36, 3) and not rest.flags.writeable
    assert np.allclose(rest, s.positions)
    assert tri.dtype == np.int32 and tri.shape == (2 * 25, 3) and not tri.flags.writeable
    assert tri.min() == 0 and tri.max() == 35


def test_stats_are_the_stats_csv_columns():
    s = drape.Simulation("hanging", overrides=TINY)
    s.run(3)
    st = s.stats()
    assert ",".join(st) == STATS_COLUMNS
    assert st["frame"] == 3 and st["kinetic"] > 0.0


def test_a_dict_scene_is_the_same_as_its_file():
    import tomllib
    with open("scenes/hanging.toml", "rb") as f:
        scene = tomllib.load(f)
    scene["cloth"]["grid"] = [6, 6]
    scene["simulation"]["substeps"] = 20
    a, b = drape.Simulation(scene), drape.Simulation("hanging", overrides=TINY)
    a.run(5), b.run(5)
    assert np.array_equal(a.positions, b.positions)


def test_overrides_and_the_libraries():
    s = drape.Simulation("hanging", overrides={"simulation.substeps": 40, **{"cloth.grid": [5, 5]}})
    assert s.dt == pytest.approx(1 / (60 * 40))
    assert "hanging" in drape.scenes() and "default" in drape.materials()
    assert drape.materials()["default"]["density"] == pytest.approx(0.2)


def test_scene_errors_are_value_errors_with_the_cli_message(tmp_path):
    with pytest.raises(drape.SceneError) as e:
        drape.Simulation("hanging", overrides={"simulation.substeps": -1})
    assert isinstance(e.value, ValueError) and "simulation.substeps" in str(e.value)
    bad = tmp_path / "bad.toml"
    bad.write_text("[simulation]\nfps = 60\nsubsteps = \"many\"\n")
    with pytest.raises(drape.SceneError) as e:
        drape.Simulation(str(bad))
    assert str(e.value).startswith(f"{bad}:3:") and e.value.line == 3
    with pytest.raises(drape.SceneError):
        drape.Simulation("no-such-scene")


def test_a_blow_up_raises_blow_up_error():
    s = drape.Simulation("hanging", overrides={"cloth.grid": [20, 20], "simulation.substeps": 1})
    with pytest.raises(drape.BlowUpError) as e:
        s.run(200)
    assert 0 < s.frame < 200
    assert isinstance(e.value, drape.Error) and "frame" in str(e.value)


def test_the_viewers_edits():
    s = drape.Simulation("hanging", overrides=TINY)
    assert s.is_pinned(0) or s.is_pinned(5)
    s.pin([17]), s.run(5)
    assert s.is_pinned(17)
    assert np.allclose(s.positions[17], s.rest_positions[17])
    s.unpin([17])
    assert not s.is_pinned(17)
    s.grab(20, (0.0, 2.0, 0.0))
    assert s.grabbed == 20
    s.run(5), s.release()
    assert s.grabbed == -1
    before = s.positions[30].copy()
    s.move([30], (0.0, 0.0, 1.0), 0.5)
    s.run(3)
    assert s.positions[30, 2] - before[2] == pytest.approx(3 / 60, rel=0.05)
    with pytest.raises(IndexError):
        s.pin([10_000])


def test_a_cut_adds_particles_and_new_arrays():
    s = drape.Simulation("hanging", overrides=TINY)
    old = s.positions
    edges = s.cut((-0.6, 1.5, 0.01), (0.6, 1.5, 0.01), at_rest=True)
    assert edges > 0
    assert len(s.positions) > len(old) and s.positions is not old
    assert len(s.rest_positions) == len(s.positions)


def test_run_calls_back_and_stops_on_false():
    s = drape.Simulation("hanging", overrides=TINY)
    seen = []
    s.run(10, callback=lambda sim: seen.append(sim.frame) or sim.frame < 4)
    assert seen == [1, 2, 3, 4] and s.frame == 4


def test_run_releases_the_gil():
    s = drape.Simulation("hanging", overrides={"cloth.grid": [20, 20]})
    frames = 60
    worker = threading.Thread(target=s.run, args=(frames,))
    seen = set()
    worker.start()
    while worker.is_alive():
        seen.add(s.frame)  # only possible while run() holds no GIL
    worker.join()
    assert s.frame == frames
    assert seen - {0, frames}, "the main thread never ran during run()"


def test_a_second_thread_on_one_simulation_is_refused():
    s = drape.Simulation("hanging", overrides={"cloth.grid": [20, 20]})
    worker = threading.Thread(target=s.run, args=(400,))
    worker.start()
    while s.frame < 1:  # the worker is inside run()
        pass
    with pytest.raises(RuntimeError, match="another thread"):
        s.step()
    assert s.frame < 400
    worker.join()


def test_the_lab_returns_dicts():
    d = drape.lab.drape("default", edge=0.02)
    assert 0.0 < d["coefficient"] < 1.0 and d["nodes"] >= 0
    assert d["shadow"].dtype == np.uint8 and d["particles"] > 100
    c = drape.lab.cantilever("default", segments=8)
    assert c["bending_length"] == pytest.approx(c["overhang"] / 2)
    assert c["rigidity"] > 0.0 and c["tries"]
    with pytest.raises(drape.SceneError):
        drape.lab.drape("no-such-material")


# Reading from another thread while run() steps a scene that tears (the state's vectors grow in
# the middle of a frame) must neither crash nor change the run. Three runs, since an unguarded
# read crashes only when it meets a tear; in a subprocess, so that a crash fails this test and
# no other.
READ_WHILE_TEARING = """
import math, threading
import numpy as np
import drape

def read_while_running(overrides, frames):
    alone = drape.Simulation("rip", overrides=overrides)
    alone.run(frames)
    s = drape.Simulation("rip", overrides=overrides)
    start = len(s.positions)
    failed = []
    def run():
        try:
            s.run(frames)
        except Exception as e:
            failed.append(e)
    worker = threading.Thread(target=run)
    worker.start()
    reads, last = 0, 0
    while worker.is_alive():
        st = s.stats()
        assert last <= st["frame"] <= frames and 0 <= st["broken_springs"] < 10 * start, st
        assert st["pieces"] in (1, 2) and math.isfinite(st["total"]) and st["kinetic"] >= 0, st
        last = st["frame"]
        assert all(math.isfinite(x) for x in s.pin_reaction())
        p = s.positions
        assert p.shape[1] == 3 and len(p) >= start and np.isfinite(p).all()
        for x in np.linspace(-0.3, 0.3, 7):  # a ray through the cloth reads all its triangles
            assert -1 <= s.pick((x, 1.0, 1.0), (0.0, 0.0, -1.0)) < 2 * start  # a tear adds a few
        s.is_pinned(0), s.frame, s.time, s.triangles
        reads += 1
    worker.join()
    assert not failed, failed
    assert s.frame == frames and s.stats()["frame"] == frames and len(s.positions) > start
    assert len(s.rest_positions) == len(s.positions)
    assert np.array_equal(s.positions, alone.positions)  # the readers changed nothing
    return reads

reads = [read_while_running({"cloth.grid": [n, n], "simulation.substeps": 40,
                             "tearing.strength": strength}, 300)
         for n, strength in ((21, 5.0), (17, 5.0), (21, 10.0))]
print("reads", min(reads))
"""


def test_reading_from_another_thread_while_a_tearing_run_steps():
    import subprocess
    import sys
    done = subprocess.run([sys.executable, "-c", READ_WHILE_TEARING], capture_output=True,
                          text=True, timeout=240)
    assert done.returncode == 0, done.stderr[-3000:]
    assert int(done.stdout.split()[-1]) > 10  # the reader ran during the run


def test_ctrl_c_stops_a_run_without_a_callback():
    import signal
    import subprocess
    import sys
    import time
    code = ("import drape\n"
            "s = drape.Simulation('hanging', overrides={'cloth.grid': [20, 20]})\n"
            "print('running', flush=True)\n"
            "s.run(1_000_000)\n")
    p = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True)
    try:
        assert p.stdout.readline().strip() == "running"
        time.sleep(0.5)  # inside run()
        p.send_signal(signal.SIGINT)
        sent = time.monotonic()
        _, err = p.communicate(timeout=20)
        assert time.monotonic() - sent < 5.0
    finally:
        p.kill()
    assert p.returncode != 0 and "KeyboardInterrupt" in err


def test_a_numpy_array_in_a_dict_scene_is_a_list():
    import tomllib
    with open("scenes/hanging.toml", "rb") as f:
        scene = tomllib.load(f)
    scene["cloth"]["grid"] = np.array([6, 6])
    scene["cloth"]["center"] = np.array([0.0, 1.5, 0.0])
    scene["simulation"]["substeps"] = np.int64(20)
    a, b = drape.Simulation(scene), drape.Simulation("hanging", overrides=TINY)
    a.run(3), b.run(3)
    assert np.array_equal(a.positions, b.positions)
    s = drape.Simulation("hanging", overrides={"cloth.grid": np.array([5, 5])})
    assert len(s.positions) == 25


def test_a_dict_scene_value_with_no_toml_form_names_its_key():
    with pytest.raises(drape.SceneError, match=r"cloth\.grid: .*set.*expected a number"):
        drape.Simulation({"cloth": {"grid": {6, 7}}})
    with pytest.raises(drape.SceneError, match=r"override cloth\.grid: .*object"):
        drape.Simulation("hanging", overrides={"cloth.grid": object()})


def test_a_callback_must_return_a_bool_or_none():
    s = drape.Simulation("hanging", overrides=TINY)
    with pytest.raises(TypeError, match=r"callback must return True, False or None.*not 1 \(int\)"):
        s.run(5, callback=lambda sim: 1)
    assert s.frame == 1
    s.run(5, callback=lambda sim: np.bool_(sim.frame < 3))  # a NumPy bool is a bool
    assert s.frame == 3


def test_non_finite_points_and_negative_durations_are_refused():
    s = drape.Simulation("hanging", overrides=TINY)
    nan, inf = float("nan"), float("inf")
    with pytest.raises(ValueError, match=r"grab: target must be three finite numbers, not \(nan"):
        s.grab(3, (nan, 0.0, 0.0))
    assert s.grabbed == -1
    with pytest.raises(ValueError, match="move: velocity must be three finite numbers"):
        s.move([3], (0.0, inf, 0.0), 1.0)
    with pytest.raises(ValueError, match="move: duration must be .* 0 or more, not -1"):
        s.move([3], (0.0, 0.0, 1.0), -1.0)
    with pytest.raises(ValueError, match="move: duration .* not nan"):
        s.move([3], (0.0, 0.0, 1.0), nan)
    with pytest.raises(ValueError, match="cut: end must be three finite numbers"):
        s.cut((0.0, 1.5, 0.0), (nan, 1.5, 0.0))
    with pytest.raises(ValueError, match="pick: direction must be three finite numbers"):
        s.pick((0.0, 1.5, 1.0), (0.0, 0.0, nan))
    s.run(3)
    assert np.isfinite(s.positions).all()


def test_a_particle_past_the_end_is_an_index_error():
    s = drape.Simulation("hanging", overrides=TINY)
    for call in (lambda: s.pin([10_000]), lambda: s.unpin([36]), lambda: s.is_pinned(-1),
                 lambda: s.grab(36, (0.0, 0.0, 0.0)), lambda: s.move([40], (0.0, 0.0, 1.0), 1.0)):
        with pytest.raises(IndexError, match=r"particle -?\d+ is out of range: the cloth has 36 "
                                             r"particles, 0 to 35"):
            call()
    with pytest.raises(IndexError):
        s.pin([7, 36])
    assert not s.is_pinned(7)  # nothing is pinned when one index is wrong


def test_the_docstrings_examples_run():
    # Every indented line of the module's docstring is an example; the class's dict example
    # has only keys the loader knows.
    import ast
    import re
    code = "\n".join(line[4:] for line in drape.__doc__.splitlines() if line.startswith("    "))
    assert "drape.Simulation({" in code
    exec(code, {})
    example = re.search(r"^\s*e\.g\. (\{.*?\})$", drape.Simulation.__doc__, re.S | re.M)
    assert example, drape.Simulation.__doc__
    scene = ast.literal_eval(" ".join(example.group(1).split()))
    drape.Simulation(scene).run(2)


def test_the_lab_refuses_a_setup_out_of_range_by_name():
    with pytest.raises(drape.SceneError, match=r"lab drape: specimen must be larger than the "
                                               r"disk .*specimen 0\.1 m, disk 0\.18 m"):
        drape.lab.drape("default", specimen=0.1, disk=0.18)
    for options, message in (({"edge": 0.0}, "edge must be from .* not 0"),
                             ({"edge": float("nan")}, "edge must be from .* not nan"),
                             ({"disk": -1.0}, "disk must be a diameter .* not -1"),
                             ({"specimen": 0.18}, "specimen must be larger than the disk")):
        with pytest.raises(drape.SceneError, match=f"lab drape: {message}"):
            drape.lab.drape("default", **options)
    with pytest.raises(drape.SceneError, match="lab cantilever: segments must be from 4 to 2000, "
                                               "not 0"):
        drape.lab.cantilever("default", segments=0)
