"""Python as a user's process: the interpreter never dies of a read, Ctrl-C answers within a
second in every long call, a `set=` key is a key, threads recording to one path each read back
their own, no temporary folder is left behind, and every argument means what it says."""
import os
import signal
import subprocess
import sys
import tempfile
import textwrap
import threading
import time

import pytest

import rwsim
from conftest import REPO, cli

SCENARIOS = REPO / "scenarios"


def child(body: str) -> subprocess.Popen:
    """A Python child that runs `body` after printing "go", and prints "interrupted" on
    KeyboardInterrupt ("finished" if the call ended first)."""
    script = (
        "import signal, sys\n"
        "signal.signal(signal.SIGINT, signal.default_int_handler)\n"
        "import numpy, rwsim\n"
        + textwrap.dedent(body)
        + "\nprint('go', flush=True)\n"
        "try:\n"
        "    call()\n"
        "    print('finished', flush=True)\n"
        "except KeyboardInterrupt:\n"
        "    print('interrupted', flush=True)\n"
    )
    return subprocess.Popen(
        [sys.executable, "-X", "faulthandler", "-c", script],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        cwd=REPO,
    )


SIXTEEN_THOUSAND_CASES = """
text = 'configuration = "implanted"\\npreload_n = 1e-3\\n' + ''.join(
    f'[[cases]]\\nlabel = "c{i}"\\npreload_n = {1e-3 * (1 + i / 16000)}\\n' for i in range(16000))
def call():
    rwsim.load_scenario(text)
"""

LONG_CALLS = {
    # Each takes several seconds (the first three took 16 s, 25 s and 15 s before the signal
    # was checked in them).
    "load_scenario": SIXTEEN_THOUSAND_CASES,
    "freq": """
s = rwsim.load_scenario('scenarios/preload.toml', set={'frequencies.points': 1000000})
def call():
    rwsim.freq(s)
""",
    "calibrate": """
s = rwsim.load_scenario('scenarios/calibrate.toml', set={'calibrate.starts': 1000})
def call():
    rwsim.calibrate(s, 'samples/g_act_measured.csv')
""",
    "read_recording": """
import os, tempfile
path = os.path.join(tempfile.mkdtemp(prefix="rwsim-test-"), "long.mcap")
rwsim.run(set={'excitation.periods': 20000}, out=path)
def call():
    try:
        rwsim.read_recording(path)
    finally:
        os.remove(path)
        os.rmdir(os.path.dirname(path))
""",
    "run": """
def call():
    rwsim.run(set={'excitation.periods': 200000, 'limits.max_samples': 100000000})
""",
    "population": """
def call():
    rwsim.population('scenarios/population.toml', set={'population.samples': 60000, 'population.sampler': 'random'})
""",
}


@pytest.mark.parametrize("name", sorted(LONG_CALLS))
def test_ctrl_c_answers_within_a_second_in_every_long_call(name):
    p = child(LONG_CALLS[name])
    try:
        assert p.stdout.readline().strip() == "go", p.stderr.read()
        time.sleep(0.5)
        t0 = time.monotonic()
        p.send_signal(signal.SIGINT)
        said = p.stdout.readline().strip()
        latency = time.monotonic() - t0
        assert said == "interrupted", f"{name}: {said!r}\n{p.stderr.read()}"
        assert latency < 1.0, f"{name}: KeyboardInterrupt {latency:.2f} s after SIGINT"
    finally:
        p.kill()
        p.communicate()


def test_reading_back_a_long_run_fits_in_a_4_gib_address_space():
    # 20 000 periods (a 70 MB recording) aborted the interpreter under this limit: the
    # read-back took about 55 bytes of memory per byte of file.
    script = textwrap.dedent(
        """
        import resource
        resource.setrlimit(resource.RLIMIT_AS, (4 << 30, 4 << 30))
        import rwsim
        r = rwsim.run(set={"excitation.periods": 20000})
        print(len(r.trajectory["t_s"]))
        """
    )
    p = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, cwd=REPO)
    assert p.returncode == 0, p.stderr[-2000:]
    # The default run records 20 samples a period (transient.samples_per_period).
    assert int(p.stdout.strip()) >= 20000 * 20


def test_a_set_key_is_a_key_of_the_registry_never_text_joined_into_toml():
    for key in ("preload_n=2e-3#", "preload_n = 5e-3\nx", "preload_n # c"):
        with pytest.raises(rwsim.InputError, match="is not a scenario key"):
            rwsim.load_scenario(set={key: 1})
    with pytest.raises(rwsim.InputError, match="did you mean `preload_n`"):
        rwsim.load_scenario(set={"preload_nn": 1e-3})
    # Values are typed by their key: text is free text, a number a number.
    assert rwsim.load_scenario(set={"description": "\U0001F600 # an ear"}).description == "\U0001F600 # an ear"
    with pytest.raises(rwsim.InputError, match="takes a number"):
        rwsim.load_scenario(set={"preload_n": "2e-3"})
    with pytest.raises(rwsim.InputError, match="takes one of"):
        rwsim.load_scenario(set={"contact": "glue"})
    deep = [1.0]
    for _ in range(100_000):
        deep = [deep]
    with pytest.raises(rwsim.InputError, match="nests too deeply"):
        rwsim.load_scenario(set={"frequencies.list_hz": deep})
    # A list of tables is a value too.
    s = rwsim.load_scenario(
        "scenarios/creep.toml", set={"rwm.long_term_branches": [{"fraction": 0.2, "tau_s": 600}]}
    )
    assert any("rwm.long_term_branches=" in a for a in s.set)
    # The CLI's --set takes one TOML value: a comment or a second line is refused.
    for arg in ("preload_n=2e-3 # note", "preload_n=2e-3#=1", "preload_n=5e-3\nx=1"):
        _, err, code = cli("freq", SCENARIOS / "preload.toml", "--set", arg, check=False)
        assert code == 2 and "more than one TOML value" in err, (arg, err)


def test_threads_recording_to_one_path_each_read_back_their_own(tmp_path):
    out = tmp_path / "shared.mcap"
    periods = {0: 7, 1: 13}
    # Each run's length alone, without out= (its own temporary file).
    alone = {i: len(rwsim.run(set={"excitation.periods": p}).trajectory["t_s"]) for i, p in periods.items()}
    assert alone[0] != alone[1]
    results, errors = {}, []

    def work(i):
        try:
            for _ in range(4):
                r = rwsim.run(set={"excitation.periods": periods[i]}, out=out)
                results.setdefault(i, []).append(len(r.trajectory["t_s"]))
        except Exception as e:  # noqa: BLE001 - the test reports every failure
            errors.append(repr(e))

    threads = [threading.Thread(target=work, args=(i,)) for i in periods]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors, errors
    # Each call read back its own run, never the other thread's.
    for i, n in results.items():
        assert set(n) == {alone[i]}, (i, n, alone)


def test_no_temporary_folder_is_left_behind(tmp_path, monkeypatch):
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    # Bad input found after the folder was made: a forward scenario is not a run.
    with pytest.raises(rwsim.InputError, match="implanted"):
        rwsim.run(SCENARIOS / "forward.toml")
    assert list(tmp_path.iterdir()) == []
    # Ctrl-C during a run without out=: nothing stays in the temporary folder.
    p = child(
        f"""
import tempfile
tempfile.tempdir = {str(tmp_path)!r}
def call():
    rwsim.run(set={{'excitation.periods': 200000, 'limits.max_samples': 100000000}})
"""
    )
    try:
        assert p.stdout.readline().strip() == "go"
        time.sleep(1.0)
        p.send_signal(signal.SIGINT)
        assert p.stdout.readline().strip() == "interrupted", p.stderr.read()
    finally:
        p.communicate(timeout=60)
    assert list(tmp_path.iterdir()) == []


def test_arguments_mean_what_they_say(tmp_path):
    implanted = SCENARIOS / "liftoff.toml"
    for bad in ("123", b"123", [[500.0]], {"f": 500}, [True]):
        with pytest.raises(rwsim.InputError, match="freqs_hz"):
            rwsim.liftoff(implanted, freqs_hz=bad)
    before = set(os.listdir("/dev"))
    for out in ("", "/dev/full", str(tmp_path)):
        with pytest.raises(rwsim.InputError, match="out = "):
            rwsim.creep(SCENARIOS / "creep.toml", out=out)
        with pytest.raises(rwsim.InputError, match="out = "):
            rwsim.run(out=out)
    assert set(os.listdir("/dev")) == before
    for call in (rwsim.population, rwsim.liftoff):
        with pytest.raises(rwsim.InputError, match=r"pass a distributed.Client"):
            call(SCENARIOS / "population.toml", client="tcp://h:8786")
        with pytest.raises(rwsim.InputError, match="distributed.Client"):
            call(SCENARIOS / "population.toml", client=object())
    for report in (None, {}, [1, 2]):
        with pytest.raises(rwsim.InputError, match="population_table"):
            rwsim.population_table(report)
