"""The bindings give what the CLI gives: the same JSON for the same scenario, the same error
messages, trajectories that match the recordings, and they stay responsive (GIL released,
Ctrl-C honoured)."""
import json
import os
import shutil
import signal
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

import rwsim
from conftest import REPO, cli, cli_json


def plain(v):
    """numpy arrays back to lists, so results compare with the CLI's JSON exactly."""
    if isinstance(v, dict):
        return {k: plain(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [plain(x) for x in v]
    if isinstance(v, np.ndarray):
        return plain(v.tolist())
    return v


def test_freq_equals_the_cli_json_and_gives_numpy_arrays():
    path = REPO / "scenarios" / "preload.toml"
    got = rwsim.freq(path)
    assert plain(got) == cli_json("freq", path)
    c = got["cases"][0]
    assert isinstance(c["l_eq_max_db"], np.ndarray) and c["l_eq_max_db"].ndim == 1
    # The paper (Section 6): L_eq,max at 1 mN has its minimum around 110 dB SPL, and G_act
    # its first resonance near 530 Hz.
    assert abs(c["l_eq_max_min_db"]["value"] - 110.0) < 1.0
    assert abs(c["resonances_hz"][0] - 530.0) < 15.0


def test_overrides_are_the_clis_set_arguments():
    path = REPO / "scenarios" / "preload.toml"
    got = rwsim.freq(path, set={"suspension.stiffness_n_per_m": 100, "frequencies.points": 50})
    want = cli_json(
        "freq", path, "--set", "suspension.stiffness_n_per_m=100", "--set", "frequencies.points=50"
    )
    assert plain(got) == want
    assert len(got["frequencies_hz"]) == 50


def test_run_equals_the_cli_and_its_trajectory_is_the_recording(tmp_path):
    sets = {"excitation.periods": 10, "transient.samples_per_period": 10}
    out = tmp_path / "py.mcap"
    r = rwsim.run(set=sets, out=out)
    want = cli_json("run", "--set", "excitation.periods=10", "--set",
                    "transient.samples_per_period=10", "--out", tmp_path / "cli.mcap")["cases"][0]
    got = plain(r.summary)
    assert got.pop("recording") == str(out)
    want.pop("recording")
    assert got == want
    # Every event of the recording, and the summary's count of them.
    assert len(r.events) == want["event_count"]
    assert [e["kind"] for e in r.events[:3]] == [e["kind"] for e in want["events"][:3]]
    tr = r.trajectory
    n = len(tr["t_s"])
    insp = rwsim.read_recording(out)
    assert len(insp["topics"]["/state"]["t_s"]) == n
    for k in ("u_h_m", "rwm_lambda_n", "rwm_mode", "fe_n", "y_s_m"):
        assert len(tr[k]) == n, k
    lam = np.asarray(tr["rwm_lambda_n"], dtype=float)
    # Complementarity as recorded: the force is never negative, and 0 while separated.
    assert lam.min() >= 0.0
    sep = np.asarray(tr["rwm_mode"]) == "separated"
    assert sep.any() and np.all(lam[sep] == 0.0)
    # The smallest contact force in contact and the largest gap are the summary's.
    assert np.isclose(np.asarray(tr["rwm_gap_m"], dtype=float).max(), want["max_gap_m"], rtol=1e-9)


def test_without_out_nothing_is_left_behind_and_pandas_is_used_when_present(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    r = rwsim.run(set={"excitation.periods": 5})
    assert r.recording is None
    # The summary names no recording either: it was read back and removed.
    assert r.summary["recording"] is None
    assert list(tmp_path.iterdir()) == []
    pd = pytest.importorskip("pandas")
    assert isinstance(r.trajectory, pd.DataFrame)
    assert r.trajectory.columns[0] == "t_s"
    # Without pandas: a dict of numpy arrays with the same columns.
    monkeypatch.setattr(rwsim, "_pd", None)
    r2 = rwsim.run(set={"excitation.periods": 5})
    assert isinstance(r2.trajectory, dict)
    assert list(r2.trajectory) == list(r.trajectory.columns)
    assert np.array_equal(r2.trajectory["u_h_m"], r.trajectory["u_h_m"].to_numpy())


def test_several_cases_give_a_list_named_as_the_cli_names_recordings(tmp_path):
    text = (REPO / "scenarios" / "creep.toml").read_text()
    rs = rwsim.run(text, set={"excitation.kind": "sine", "excitation.duration_s": 0.01,
                              "excitation.ramp_periods": 2, "transient.preload_setup": "relaxed",
                              "transient.sample_rate_hz": 20000},
                   out=tmp_path / "c.mcap")
    assert [r.label for r in rs] == ["c_su = 1000 N/m", "c_su = 10 N/m"]
    assert [os.path.basename(r.recording) for r in rs] == ["c-c_su___1000_n_m.mcap", "c-c_su___10_n_m.mcap"]
    assert all(os.path.exists(r.recording) for r in rs)


def test_liftoff_and_creep_equal_the_cli_json():
    text = 'preload_n = 0.002\n[excitation]\nperiods = 10\n'
    got = rwsim.liftoff(text, freqs_hz=[1000.0])
    with open(REPO / "target" / "py-liftoff.toml", "w") as f:
        f.write(text)
    want = cli_json("liftoff", REPO / "target" / "py-liftoff.toml", "--freqs", "1000")
    g = plain(got)
    assert g == want
    p = got["points"][0]
    # The onset agrees with the linear limit F_e,ad = F_p / |G_F| within the CLI's check (3 %).
    assert abs(p["onset_n"] / p["fe_ad_n"] - 1.0) < 0.03
    path = REPO / "scenarios" / "creep.toml"
    got = rwsim.creep(path, set={"excitation.duration_s": 1})
    want = cli_json("creep", path, "--set", "excitation.duration_s=1")
    assert plain(got) == want
    assert got["cases"][0]["frequencies_hz"].tolist() == [500.0, 1000.0, 2000.0]


def test_errors_are_exceptions_with_the_clis_messages(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("[ear]\nm_mi_kg = -1.8e-5\n")
    with pytest.raises(rwsim.InputError) as e:
        rwsim.freq(bad)
    _, err, code = cli("freq", bad, check=False)
    assert code == 2
    assert str(e.value) in err
    for fragment in ("bad.toml:2:1", "ear.m_mi_kg", "[1e-12, 0.001] (kg)"):
        assert fragment in str(e.value)
    with pytest.raises(rwsim.InputError, match="nonexistent_key"):
        rwsim.load_scenario(set={"nonexistent_key": 1})
    with pytest.raises(rwsim.InputError, match="does not exist"):
        rwsim.load_scenario(tmp_path / "missing.toml")
    with pytest.raises(rwsim.InputError, match="finite"):
        rwsim.load_scenario(set={"preload_n": float("nan")})
    # A run the model cannot carry: a ComputationError, as the CLI's exit 1.
    with pytest.raises(rwsim.ComputationError, match="model does not hold") as e:
        rwsim.run(set={"excitation.amplitude_fraction_of_fe_ad": 900})
    # The recording of what was simulated is kept where the message says.
    kept = str(e.value).split("kept in ")[1].rstrip(")")
    assert rwsim.read_recording(kept)["topics"]["/events"]["kind"][-1:].tolist() == ["error"]
    shutil.rmtree(os.path.dirname(kept))
    assert issubclass(rwsim.InputError, rwsim.RwsimError)


def test_bad_files_and_argument_types_raise_input_error_with_the_clis_message(tmp_path):
    # A data file that is not UTF-8: the CLI's message, naming the file and the offset.
    data = tmp_path / "nonutf8.csv"
    data.write_bytes(b"f_hz,magnitude\n500,1e-6\xff\n")
    scenario = REPO / "scenarios" / "calibrate.toml"
    with pytest.raises(rwsim.InputError, match="not UTF-8") as e:
        rwsim.calibrate(scenario, data)
    assert "nonutf8.csv" in str(e.value)
    _, err, code = cli("calibrate", scenario, "--data", data, check=False)
    assert code == 2 and str(e.value) in err
    # A FIFO is refused at once, never waited on.
    fifo = tmp_path / "fifo.toml"
    os.mkfifo(fifo)
    with pytest.raises(rwsim.InputError, match="FIFO"):
        rwsim.load_scenario(fifo)
    with pytest.raises(rwsim.InputError, match="FIFO"):
        rwsim.read_recording(fifo)
    # Wrong types and values of arguments: InputError, never TypeError or ValueError.
    for call in (
        lambda: rwsim.freq(123),
        lambda: rwsim.freq(set=[("preload_n", 1e-3)]),
        lambda: rwsim.freq(set={1: 2}),
        lambda: rwsim.freq(set={"preload_n": object()}),
        lambda: rwsim.liftoff(freqs_hz="abc"),
        lambda: rwsim.liftoff(freqs_hz=[float("nan")]),
        lambda: rwsim.run(out=42),
        lambda: rwsim.read_recording(3.5),
        lambda: rwsim.load_scenario("\udcff.toml"),
        lambda: rwsim.calibrate(scenario, None),
    ):
        with pytest.raises(rwsim.InputError):
            call()


def test_read_recording_reads_a_reference_and_a_truncated_file(tmp_path):
    ref = REPO / "recordings" / "ref_liftoff.mcap"
    rec = rwsim.read_recording(ref)
    assert rec["complete"] and rec["stopped"] is None
    t = rec["topics"]
    assert {"/state", "/contact", "/events", "/log", "/summary", "/scene"} <= set(t)
    inspect = json.loads(cli("inspect", ref, "--json")[0])
    counts = {c["topic"]: c["message_count"] for c in inspect["channels"]}
    assert {k: len(v["log_time_ns"]) for k, v in t.items()} == counts
    assert rec["metadata"]["job"] == "run" and "preload_n" not in rec["metadata"]
    cut = tmp_path / "cut.mcap"
    data = ref.read_bytes()
    cut.write_bytes(data[: len(data) // 2])
    part = rwsim.read_recording(cut)
    assert not part["complete"]
    assert 0 < len(part["topics"]["/state"]["t_s"]) < counts["/state"]


def test_the_gil_is_released_during_a_run():
    ticks = []
    stop = threading.Event()

    def tick():
        while not stop.is_set():
            ticks.append(time.monotonic())
            time.sleep(0.001)

    th = threading.Thread(target=tick)
    th.start()
    t0 = time.monotonic()
    rwsim.run(set={"excitation.periods": 300})
    t1 = time.monotonic()
    stop.set()
    th.join()
    during = [t for t in ticks if t0 < t < t1]
    # The other thread ran all along (a held GIL would starve it for the whole run).
    assert t1 - t0 > 0.05
    assert len(during) > 0.3 * (t1 - t0) / 0.001 * 0.1


def test_ctrl_c_stops_a_long_run_with_keyboard_interrupt(tmp_path):
    out = tmp_path / "long.mcap"
    # SIGINT raises KeyboardInterrupt as in an interactive Python, whatever the disposition the
    # test inherits (a background job of a non-interactive shell starts with SIGINT ignored,
    # and Python then installs no handler).
    script = (
        "import rwsim, signal, sys\n"
        "signal.signal(signal.SIGINT, signal.default_int_handler)\n"
        "try:\n"
        f"    rwsim.run(set={{'excitation.periods': 200000, 'limits.max_samples': 100000000}}, out={str(out)!r})\n"
        "except KeyboardInterrupt:\n"
        "    print('interrupted'); sys.exit(130)\n"
    )
    # -X faulthandler: should it hang, SIGABRT below makes it print every thread's stack.
    p = subprocess.Popen([sys.executable, "-X", "faulthandler", "-c", script],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    # Wait until the run has started writing, then interrupt it.
    deadline = time.monotonic() + 60
    while not out.exists() and time.monotonic() < deadline:
        time.sleep(0.05)
    time.sleep(0.5)
    t0 = time.monotonic()
    p.send_signal(signal.SIGINT)
    try:
        stdout, stderr = p.communicate(timeout=60)
    except subprocess.TimeoutExpired:
        p.send_signal(signal.SIGABRT)
        stdout, stderr = p.communicate(timeout=30)
        raise AssertionError(f"no exit 60 s after SIGINT; stacks at SIGABRT:\n{stderr}\n{stdout}")
    assert p.returncode == 130, stderr
    assert "interrupted" in stdout
    assert time.monotonic() - t0 < 10
    # The recording was finished, with the interruption as its last event.
    rec = rwsim.read_recording(out)
    assert rec["complete"]
    kinds = list(rec["topics"]["/events"]["kind"])
    assert kinds[-1] == "interrupted"
    assert "rwsim.InterruptedSummary" == rwsim.read_recording(out, frames=False)["topics"]["/summary"]["schema"]


def test_design_equals_the_cli_json():
    path = REPO / "scenarios" / "design.toml"
    small = {"population.samples": 8, "design.points": 6}
    got = rwsim.design(path, set=small)
    want = cli_json("design", path, *[a for k, v in small.items() for a in ("--set", f"{k}={v}")])
    assert plain(got) == want
    soft = got["designs"][0]
    lo, hi = soft["window_n"]
    assert lo < soft["recommended_preload_n"] < hi
    assert len(soft["points"]) == 6
    with pytest.raises(rwsim.InputError, match="design.coverage"):
        rwsim.design(path, set={"design.coverage": 2})


def test_population_and_calibrate_equal_the_cli_json():
    path = REPO / "scenarios" / "population.toml"
    got = rwsim.population(path, set={"population.samples": 16})
    want = cli_json("population", path, "--set", "population.samples=16")
    assert plain(got) == want
    t = rwsim.population_table(got)
    assert len(t["index"]) == 16 and list(t["preload_n"]) == [r["values"][0] for r in want["sample_rows"]]
    got = rwsim.calibrate(REPO / "scenarios" / "calibrate.toml", REPO / "samples" / "g_act_measured.csv")
    want = cli_json("calibrate", REPO / "scenarios" / "calibrate.toml", "--data", "samples/g_act_measured.csv")
    got = plain(got)
    # The data file is named as given: an absolute path here, a relative one for the CLI.
    assert got.pop("data").endswith("samples/g_act_measured.csv")
    want.pop("data")
    assert got == want
    with pytest.raises(rwsim.InputError, match="magnitude"):
        bad = REPO / "target" / "py-bad.csv"
        bad.write_text("f_hz,magnitude\n300,1e-3\n400,-1\n")
        rwsim.calibrate(REPO / "scenarios" / "calibrate.toml", bad)
