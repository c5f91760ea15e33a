"""read_recording streams: its tables equal the ones built in Python from the raw messages
(a second method), a subset (topics, a time range) is the same rows as the whole, and
reading more than max_bytes is refused with the estimate."""
import json
import re

import numpy as np
import pytest

import rwsim
from conftest import REPO, cli


def columns_from_messages(messages, log_time_ns):
    """The tables as the bindings built them before they streamed: every field a column in
    first-seen order, t_s first; all numbers a float array, else an object array with None
    where a message lacks the field."""
    keys = []
    for m in messages:
        for k in m:
            if k not in keys:
                keys.append(k)
    keys.sort(key=lambda k: k != "t_s")
    cols = {"log_time_ns": np.asarray(log_time_ns, dtype=np.int64)}
    for k in keys:
        vals = [m.get(k) for m in messages]
        if all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in vals):
            cols[k] = np.asarray(vals, dtype=float)
        else:
            arr = np.empty(len(vals), dtype=object)
            arr[:] = vals
            cols[k] = arr
    return cols


def as_dict(table):
    """A DataFrame or a dict of arrays as a dict of arrays."""
    if hasattr(table, "to_dict"):
        return {k: table[k].to_numpy() for k in table.columns}
    return table


def same_columns(got, want):
    assert list(got) == list(want)
    for k in want:
        g, w = got[k], want[k]
        assert g.dtype == w.dtype, k
        if w.dtype == object:
            assert g.tolist() == w.tolist(), k
        else:
            assert np.array_equal(g, w), k


@pytest.fixture(scope="module")
def json_recording(tmp_path_factory):
    out = tmp_path_factory.mktemp("json") / "json.mcap"
    cli("run", "--set", "recording.encoding=json", "--out", out)
    return out


def test_the_tables_equal_those_built_from_the_raw_messages(tmp_path, json_recording):
    cut = tmp_path / "cut.mcap"
    data = (REPO / "recordings" / "ref_liftoff.mcap").read_bytes()
    cut.write_bytes(data[: len(data) * 2 // 3])
    for path in [REPO / "recordings" / "ref_liftoff.mcap", REPO / "recordings" / "ref_layer.mcap", cut, json_recording]:
        raw = rwsim.read_recording(path, frames=False)
        rec = rwsim.read_recording(path)
        assert set(rec["topics"]) == set(raw["topics"])
        for topic, t in raw["topics"].items():
            same_columns(as_dict(rec["topics"][topic]), columns_from_messages(t["messages"], t["log_time_ns"]))
        for k in ("metadata", "scenario", "complete", "stopped", "crc_failures"):
            assert rec[k] == raw[k], k
    assert not rwsim.read_recording(cut)["complete"]
    assert "stops inside a record" in rwsim.read_recording(cut)["stopped"]


def test_a_subset_is_the_same_rows_as_the_whole():
    path = REPO / "recordings" / "ref_liftoff.mcap"
    whole = as_dict(rwsim.read_recording(path)["topics"]["/state"])
    only = rwsim.read_recording(path, topics=["/state", "/events"])
    assert set(only["topics"]) == {"/state", "/events"}
    same_columns(as_dict(only["topics"]["/state"]), whole)
    a, b = 0.010, 0.0200001
    part = as_dict(rwsim.read_recording(path, topics=["/state"], time_range_s=(a, b))["topics"]["/state"])
    keep = (whole["t_s"] >= a - 1e-12) & (whole["t_s"] <= b + 1e-12)
    assert 0 < keep.sum() < len(keep)
    same_columns(part, {k: v[keep] for k, v in whole.items()})


def test_reading_more_than_asked_for_is_refused_with_the_estimate():
    path = REPO / "recordings" / "ref_liftoff.mcap"
    with pytest.raises(rwsim.InputError) as e:
        rwsim.read_recording(path, max_bytes=10_000)
    msg = str(e.value)
    assert "ref_liftoff.mcap" in msg and "more than 10000 bytes" in msg and "topics=" in msg
    for bad in [dict(max_bytes=0), dict(max_bytes=True), dict(topics="/state"), dict(time_range_s=(1.0, 0.5)),
                dict(time_range_s=(float("nan"), 1.0)), dict(time_range_s="soon")]:
        with pytest.raises(rwsim.InputError):
            rwsim.read_recording(path, **bad)


def test_a_file_that_is_no_recording_is_refused(tmp_path):
    empty = tmp_path / "empty.mcap"
    empty.write_bytes(b"")
    text = tmp_path / "text.mcap"
    text.write_text("hello")
    for p in (empty, text):
        for frames in (True, False):
            with pytest.raises(rwsim.InputError, match="not an MCAP file"):
                rwsim.read_recording(p, frames=frames)


def test_the_documented_pypi_reader_snippet_decodes_every_message(tmp_path, json_recording):
    """The snippet of docs/TIME_DOMAIN.md ("Reading a recording with the PyPI `mcap` reader"),
    run as it stands on a protobuf recording with its scene and on a JSON one: every message of
    every channel is decoded (the counts are rwsim inspect's), where the protobuf decoder alone
    raised DecoderNotFoundError."""
    import subprocess
    import sys

    doc = (REPO / "docs" / "TIME_DOMAIN.md").read_text()
    after = doc.split("Reading a recording with the PyPI `mcap` reader", 1)[1]
    snippet = after.split("```python\n", 1)[1].split("```", 1)[0]
    assert 'open("recordings/default.mcap", "rb")' in snippet
    (tmp_path / "recordings").mkdir()
    scene = tmp_path / "recordings" / "default.mcap"
    cli("run", "--set", "recording.scene=true", "--out", scene)
    for rec in (scene, json_recording):
        if rec != scene:
            scene.write_bytes(rec.read_bytes())
        p = subprocess.run([sys.executable, "-c", snippet], cwd=tmp_path, capture_output=True, text=True)
        assert p.returncode == 0, p.stderr[-2000:]
        # One line "topic log_time message" per message (a protobuf message prints on
        # several lines, its fields after the first).
        seen = {}
        for line in p.stdout.splitlines():
            m = re.match(r"(/\S+) (\d+) ", line)
            if m:
                seen[m[1]] = seen.get(m[1], 0) + 1
        inspected = json.loads(cli("inspect", scene, "--json")[0])
        want = {c["topic"]: c["message_count"] for c in inspected["channels"]}
        assert seen == want


def test_an_uncompressed_recording_reads_as_the_zstd_one(tmp_path):
    zstd, none = tmp_path / "zstd.mcap", tmp_path / "none.mcap"
    cli("run", "--out", zstd)
    cli("run", "--set", "recording.compression=none", "--out", none)
    a, b = rwsim.read_recording(zstd), rwsim.read_recording(none)
    assert none.stat().st_size > 1.5 * zstd.stat().st_size
    assert b["complete"] and not b["crc_failures"]
    dense = ["/state", "/contact", "/excitation", "/events", "/log"]
    for topic in dense:
        same_columns(as_dict(b["topics"][topic]), as_dict(a["topics"][topic]))
    # Cut inside its data: the rows read are the first rows of the whole file's.
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(none.read_bytes()[: none.stat().st_size * 2 // 3])
    part = rwsim.read_recording(cut)
    assert not part["complete"]
    whole = as_dict(b["topics"]["/state"])
    rows = as_dict(part["topics"]["/state"])
    n = len(rows["t_s"])
    assert 0 < n < len(whole["t_s"])
    same_columns(rows, {k: v[:n] for k, v in whole.items()})
