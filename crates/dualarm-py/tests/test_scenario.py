"""`run_scenario`: the summary of `dualarm run` (the same dict as summary.json, bit for bit), the
same files with `out`, errors naming the file and key, and the GIL released while it runs."""

import json
import subprocess
import threading
import time

import pytest

import dualarm
from conftest import MODELS, SCENARIOS

CASE_B = SCENARIOS / "paper" / "caseB_ideal.toml"


def small_scenario(extra="", model=None):
    model = model or (MODELS / "planar3r.toml")
    return f"""
name = "small"
duration_s = 1.0
period_s = 0.01
[arms.a]
model = "{model}"
initial_joints = [0.3, 1.2, -0.6]
[[arms.a.joint_limits]]
joint = 2
lower = -1.7
upper = 3.14
band = 0.2
gain = 20.0
[arms.b]
model = "{model}"
base = {{ xyz = [3.0, 0.0, 0.0], rpy = [0.0, 0.0, 3.141592653589793] }}
initial_joints = [0.4, -1.0, 0.3]
[relative]
components = ["x", "y", "rz"]
[task]
components = ["x", "y", "rz"]
[[task.segments]]
type = "line"
velocity = [0.01, 0.0]
duration_s = 0.5
{extra}
"""


@pytest.fixture(scope="module")
def case_b_by_cli(cli_path, tmp_path_factory):
    out = tmp_path_factory.mktemp("cli") / "caseB"
    run = subprocess.run(
        [str(cli_path), "run", str(CASE_B), "--out", str(out)], capture_output=True, text=True
    )
    assert run.returncode == 0, run.stderr
    return out


def test_summary_equals_the_cli_summary_json_bit_for_bit(case_b_by_cli):
    summary = dualarm.run_scenario(CASE_B)
    reference = json.loads((case_b_by_cli / "summary.json").read_text())
    # Same keys in the same order, same values (floats compared exactly: JSON text is the shortest
    # form that reads back to the same float64).
    assert list(summary) == list(reference)
    assert summary == reference
    assert summary["scenario"] == "caseB_ideal"
    assert summary["steps"] == 100001
    assert summary["failed_steps"] == 0
    # The paper's claim of Case B: the relative pose is kept while the limits act.
    assert summary["max_relative_position_error_m"] < 1e-6
    assert [(j["arm"], j["joint"]) for j in summary["joint_limits"]] == [("a", 3)]


def test_out_writes_the_same_files_as_dualarm_run(case_b_by_cli, tmp_path):
    out = tmp_path / "run"
    summary = dualarm.run_scenario(str(CASE_B), out=out)
    assert sorted(p.name for p in out.iterdir()) == ["log.csv", "summary.json"]
    for name in ("log.csv", "summary.json"):
        assert (out / name).read_bytes() == (case_b_by_cli / name).read_bytes(), name
    assert json.loads((out / "summary.json").read_text()) == summary


def test_out_refuses_another_run_unless_forced(tmp_path):
    scenario = tmp_path / "small.toml"
    scenario.write_text(small_scenario())
    out = tmp_path / "out"
    dualarm.run_scenario(scenario, out=out)
    before = (out / "summary.json").read_bytes()
    with pytest.raises(dualarm.OutputError, match="holds another run") as e:
        dualarm.run_scenario(scenario, out=out)
    assert "force=True" in str(e.value)
    assert e.value.path == str(out)
    assert (out / "summary.json").read_bytes() == before
    dualarm.run_scenario(scenario, out=out, force=True)
    # A file where the directory should be.
    (tmp_path / "file").write_text("x")
    with pytest.raises(dualarm.OutputError, match="not a directory"):
        dualarm.run_scenario(scenario, out=tmp_path / "file")


def test_out_is_replaced_whole_and_never_over_files_dualarm_did_not_write(tmp_path):
    """`out` is written as `dualarm run --out` writes it (the same library code): beside it, then
    put in its place; a directory holding a user's files is refused even with `force`."""
    scenario = tmp_path / "small.toml"
    scenario.write_text(small_scenario())
    out = tmp_path / "out"
    dualarm.run_scenario(scenario, out=out)
    (out / "figures").mkdir()
    (out / "figures" / "old.svg").write_text("<svg/>")
    dualarm.run_scenario(scenario, out=out, force=True)
    # The old run's figures went with it, and nothing is left beside the directory.
    assert sorted(p.name for p in out.iterdir()) == ["log.csv", "summary.json"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out", "small.toml"]

    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "notes.txt").write_text("mine")
    with pytest.raises(dualarm.OutputError, match="not part of a run \\(notes.txt\\)") as e:
        dualarm.run_scenario(scenario, out=mine, force=True)
    assert e.value.path == str(mine) and "choose another `out`" in str(e.value)
    assert sorted(p.name for p in mine.iterdir()) == ["notes.txt"]

    with pytest.raises(dualarm.OutputError, match="needs a directory name of its own"):
        dualarm.run_scenario(scenario, out=".")
    # A directory that cannot be created: the message names it and gives the cause.
    with pytest.raises(dualarm.OutputError, match="cannot create .*small.toml: ") as e:
        dualarm.run_scenario(scenario, out=scenario / "run")
    assert e.value.path == str(scenario)


def test_scenario_errors_name_the_file_and_the_key(tmp_path):
    with pytest.raises(dualarm.ScenarioError, match="cannot read scenario file") as e:
        dualarm.run_scenario(tmp_path / "missing.toml")
    assert e.value.path.endswith("missing.toml") and e.value.key is None

    misspelled = tmp_path / "misspelled.toml"
    misspelled.write_text(small_scenario("[controller]\nactivaton = 'smooth'\n"))
    with pytest.raises(dualarm.ScenarioError) as e:
        dualarm.run_scenario(misspelled)
    assert str(misspelled) in str(e.value) and "activaton" in str(e.value)
    assert e.value.key is not None and e.value.key.startswith("controller")

    bad_value = tmp_path / "bad_value.toml"
    bad_value.write_text(small_scenario().replace("period_s = 0.01", "period_s = -0.01"))
    with pytest.raises(dualarm.ScenarioError, match="period_s") as e:
        dualarm.run_scenario(bad_value)
    assert e.value.key == "period_s"

    no_model = tmp_path / "no_model.toml"
    no_model.write_text(small_scenario(model=tmp_path / "nowhere.toml"))
    with pytest.raises(dualarm.ScenarioError, match="nowhere.toml") as e:
        dualarm.run_scenario(no_model)
    assert e.value.key == "arms.a.model"
    # Nothing was written for a run that could not start.
    with pytest.raises(dualarm.ScenarioError):
        dualarm.run_scenario(no_model, out=tmp_path / "never")
    assert not (tmp_path / "never").exists()


def test_other_python_threads_run_while_a_scenario_runs():
    """With the GIL held for the whole run, the main thread could not take a single step between
    the worker's entry into run_scenario and its return; released, it takes many."""
    window = {}

    def worker():
        window["start"] = time.perf_counter()
        window["summary"] = dualarm.run_scenario(CASE_B)
        window["end"] = time.perf_counter()

    ticks = []
    thread = threading.Thread(target=worker)
    thread.start()
    while thread.is_alive():
        ticks.append(time.perf_counter())
        time.sleep(0.0005)  # releases the GIL; waking up needs it back
    thread.join()
    start, end = window["start"], window["end"]
    margin = 0.1 * (end - start)
    inside = [t for t in ticks if start + margin < t < end - margin]
    assert window["summary"]["steps"] == 100001
    assert len(inside) >= 10, f"{len(inside)} main-thread steps during a {end - start:.3f} s run"


def long_scenario(tmp_path, duration_s=3.0):
    """The small scenario at 1 kHz: 1 + 1000·duration_s steps."""
    text = small_scenario().replace("duration_s = 1.0", f"duration_s = {duration_s}")
    path = tmp_path / "long.toml"
    path.write_text(text.replace("period_s = 0.01", "period_s = 0.001"))
    return path


def test_progress_is_called_every_1000_steps_and_at_the_end(tmp_path):
    calls = []
    summary = dualarm.run_scenario(long_scenario(tmp_path), progress=lambda d, t: calls.append((d, t)))
    assert calls == [(1000, 3001), (2000, 3001), (3000, 3001), (3001, 3001)]
    assert summary["steps"] == 3001


def test_an_exception_in_progress_stops_the_run_and_writes_nothing(tmp_path):
    out = tmp_path / "run"
    dualarm.run_scenario(long_scenario(tmp_path, 1.0), out=out)
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    calls = []

    def stop(done, total):
        calls.append(done)
        if done >= 2000:
            raise RuntimeError("enough")

    with pytest.raises(RuntimeError, match="enough"):
        dualarm.run_scenario(long_scenario(tmp_path), out=out, force=True, progress=stop)
    assert calls == [1000, 2000]
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["long.toml", "run"]


def test_ctrl_c_stops_a_long_run_without_progress(tmp_path):
    """SIGINT while the run holds no GIL: KeyboardInterrupt within 1000 steps, nothing written."""
    path = long_scenario(tmp_path, 999.0)  # 999 001 steps: over a second, 5× the wait
    out = tmp_path / "run"
    timer = threading.Timer(0.2, __import__("_thread").interrupt_main)
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            dualarm.run_scenario(path, out=out)
    finally:
        timer.cancel()
    # Without the check the run goes to its end, writes `out`, and the interrupt is raised only
    # after it returns.
    assert not out.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["long.toml"]


def test_describe_is_what_dualarm_check_prints(cli_path, tmp_path):
    path = tmp_path / "small.toml"
    path.write_text(small_scenario())
    text = dualarm.load_scenario(path).describe()
    check = subprocess.run([str(cli_path), "check", str(path)], capture_output=True, text=True)
    assert check.returncode == 0, check.stderr
    assert text == check.stdout
    assert "  level 1: relative_b (b's tool in a's tool frame), 3 rows [x, y, rz]" in text


def test_an_exception_at_the_last_call_of_progress_also_writes_nothing(tmp_path):
    out = tmp_path / "run"

    def stop_at_the_end(done, total):
        if done == total:
            raise RuntimeError("at the end")

    with pytest.raises(RuntimeError, match="at the end"):
        dualarm.run_scenario(long_scenario(tmp_path, 1.0), out=out, progress=stop_at_the_end)
    assert not out.exists()


def test_a_scenarios_notes_are_warned_of_on_load_and_run(tmp_path):
    """A segment that ends after the run loads with a note (`dualarm run` prints it): Python warns
    of it, and lists it in `Scenario.notes`; a shipped scenario has none."""
    path = tmp_path / "long_segment.toml"
    path.write_text(small_scenario().replace("duration_s = 0.5", "duration_s = 2.5"))
    with pytest.warns(UserWarning, match=r"note: scenario file .*long_segment\.toml: task\.segments") as caught:
        scenario = dualarm.load_scenario(path)
    assert len(caught) == len(scenario.notes) == 1
    assert "(line " in scenario.notes[0]
    with pytest.warns(UserWarning, match="note: "):
        dualarm.run_scenario(path)
    assert dualarm.load_scenario(CASE_B).notes == []
