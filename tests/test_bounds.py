"""No input runs without end, fills the disk or exhausts memory, and none is a traceback
(docs/model.md §2, §4, §8): rate, time-gap, YAML, laser and weight bounds; corrupt,
unindexed, statistics-less and piped MCAP logs; deeply nested JSON."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import threading
from pathlib import Path

import pytest
import yaml
from conftest import HANG_GUARD_S, ROOT, assert_one_line_error
from hypothesis import given, settings
from hypothesis import strategies as st
from mcap.writer import IndexType, Writer
from rawlogs import BLUE_BOX, ROOM_AND_SOFA, write_raw_log

from semnet_cli.io.mcap_log import LogWriter
from semnet_cli.io.messages import LogMessage
from semnet_cli.io.sampling import iter_samples

ONT = "ontologies/apartment.yaml"
WORLD = ROOT / "demos" / "moving_object" / "world.yaml"


def jsonl(*records) -> str:
    return "".join(json.dumps(r) + "\n" for r in records)


# ----------------------------------------------------------------------------- YAML


BOMB = "semnet: 1\na: &a [x, x, x, x, x, x, x, x, x]\n" + "".join(
    f"{b}: &{b} [{', '.join([f'*{a}'] * 9)}]\n" for a, b in zip("abcdefgh", "bcdefghi")
)


@pytest.mark.parametrize(
    ("text", "fragments"),
    [
        (BOMB, [":7:", "aliases expand this to", "alias bomb"]),
        ("semnet: 1\nnodes: &n\n  a: *n\n", [":2:", "recursive alias"]),
        ("semnet: 1\nx: " + "[" * 150 + "]" * 150 + "\n", [":2:", "nested more than 100 levels"]),
        ("semnet: 1\nx: " + "[" * 5000 + "]" * 5000 + "\n", ["malformed YAML", "nesting depth"]),
        ("semnet: 1\nname: t\ndefaults: {rate: 1.0e12}\nnodes: {a: {}}\n", [":3:", "rate must be", "got 1e+12"]),
    ],
    ids=["billion-laughs", "recursive-alias", "deep-nesting", "deeper-than-libyaml", "exponent-float"],
)
def test_yaml_that_would_exhaust_memory_or_recurse_is_one_line_with_the_line(tmp_path, semnet, text, fragments):
    path = tmp_path / "o.yaml"
    path.write_text(text)
    assert_one_line_error(semnet("validate", path), str(path), *fragments)


def test_yaml_numbers_with_an_exponent_are_numbers_and_a_few_aliases_are_fine(tmp_path, semnet):
    path = tmp_path / "o.yaml"
    path.write_text("semnet: 1\nname: t\ndefaults: {rate: 1e1, half_life: 5.0E-1}\nnodes: {a: &x {label: A}, b: *x}\n")
    proc = semnet("validate", path)
    assert proc.returncode == 0, proc.stderr
    from semnet_cli.core.ontology_file import load_ontology
    from semnet_cli.io.yamlfile import dump_yaml, parse_yaml

    assert load_ontology(path).params().rate == 10.0
    assert parse_yaml(dump_yaml({"s": "1e5"})).data == {"s": "1e5"}  # such strings are quoted when written


# ----------------------------------------------------------------------------- rates, durations, sizes


@pytest.fixture
def network_text(steady_workflow) -> str:
    return steady_workflow.network.read_text()


@pytest.mark.parametrize(
    "args",
    [
        ["record-history", "--ontology", ONT, "--input", "{raw}", "--rate", "1e12"],
        ["record-history", "--ontology", ONT, "--input", "{raw}", "--rate", "1e-9"],
        ["record-history", "--ontology", ONT, "--input", "{raw}", "--decay-delay", "1e300"],
        ["learn", "--ontology", ONT, "--history", "{history}", "--demo", "{demo}", "--rate", "inf"],
        ["learn", "--ontology", ONT, "--history", "{history}", "--demo", "{demo}", "--psl-rate", "1e9", "--replace"],
        ["simulate", "--world", str(WORLD), "--script", "explore", "--duration", "1e9"],
        ["simulate", "--world", str(WORLD), "--script", "explore", "--seed", "-1"],
    ],
    ids=["rate-huge", "rate-tiny", "decay-delay", "learn-rate", "psl-rate", "sim-duration", "negative-seed"],
)
def test_absurd_rates_and_durations_are_refused(tmp_path, semnet, steady_workflow, args):
    names = {"raw": steady_workflow.raw_history, "history": steady_workflow.history, "demo": steady_workflow.demo}
    out = tmp_path / "out.mcap"
    proc = semnet(*(a.format(**names) for a in args), "--out", out)
    assert_one_line_error(proc, "must be")
    assert not out.exists() and not list(tmp_path.iterdir())


@pytest.mark.parametrize(
    ("old", "new", "fragment"),
    [
        ("  rate: 10.0\n", "  rate: 1.0e12\n", "rate must be"),
        ("    box: 0.", "    box: .nan #", "weight must be a number from 0 to 1"),
        ("    box: 0.", "    box: -0.", "weight must be a number from 0 to 1"),
        ("    box: 0.", "    box: .inf #", "weight must be a number from 0 to 1"),
        ("    box: 0.", "    box: 1.0e300 #", "weight must be a number from 0 to 1"),
        (
            "  - - box1\n    - box\n    - is-a\n",
            "  - {a: box1, b: box, type: is-a, weight: 1.0e308}\n",
            "at most 1e+06",
        ),
    ],
    ids=["network-rate", "weight-nan", "weight-negative", "weight-inf", "weight-huge", "link-weight"],
)
def test_a_bad_network_number_is_refused_by_validate_and_perform(tmp_path, semnet, steady_workflow, old, new, fragment):
    text = steady_workflow.network.read_text()
    assert old in text
    net = tmp_path / "n.yaml"
    net.write_text(text.replace(old, new, 1))
    assert_one_line_error(semnet("validate", net), f"{net}:", fragment)
    out = tmp_path / "p.mcap"
    proc = semnet("perform", "--network", net, "--input", steady_workflow.raw_red_ball, "--out", out)
    assert_one_line_error(proc, f"{net}:", fragment)
    assert sorted(tmp_path.iterdir()) == [net]


def test_validate_checks_the_psl_block_as_perform_reads_it(tmp_path, semnet, steady_workflow):
    data = yaml.safe_load(steady_workflow.network.read_text())
    data["contexts"]["moving_object"]["psl"]["library"]["hypotheses"]["node"][0] = 999
    net = tmp_path / "n.yaml"
    net.write_text(yaml.safe_dump(data, sort_keys=False))
    line = next(i for i, ln in enumerate(net.read_text().splitlines(), 1) if ln == "    psl:")
    assert_one_line_error(semnet("validate", net), f"{net}:{line}:", "PSL library")
    out = tmp_path / "p.mcap"
    proc = semnet("perform", "--network", net, "--input", steady_workflow.raw_red_ball, "--out", out)
    assert_one_line_error(proc, f"{net}:{line}:", "PSL library")
    assert sorted(tmp_path.iterdir()) == [net]


@pytest.mark.parametrize(
    ("old", "new", "fragment"),
    [
        ("beams: 181", "beams: 100000000", "laser beams must be <= 2048"),
        ("physics: {rate: 20,", "physics: {rate: 1.0e9,", "physics rate must be <= 1000"),
    ],
    ids=["laser-beams", "physics-rate"],
)
def test_a_world_asking_too_much_is_refused(tmp_path, semnet, old, new, fragment):
    text = WORLD.read_text().replace("../../ontologies/", f"{ROOT}/ontologies/")
    assert old in text
    world = tmp_path / "world.yaml"
    world.write_text(text.replace(old, new))
    out = tmp_path / "raw.mcap"
    proc = semnet("simulate", "--world", world, "--script", "explore", "--duration", "1", "--out", out)
    assert_one_line_error(proc, f"{world}:", fragment)
    assert sorted(tmp_path.iterdir()) == [world]


# ----------------------------------------------------------------------------- time


def test_a_clock_jump_on_stdin_starts_a_new_run_instead_of_filling_the_gap(tmp_path, semnet):
    rfid = {"topic": "/rfid", "msg": {"tags": [BLUE_BOX]}}
    text = jsonl({"t": 0, **rfid}, {"t": 0.1, **rfid}, {"t": 1.7e9, **rfid}, {"t": 1.7e9 + 0.1, **rfid})
    out = tmp_path / "h.mcap"
    proc = semnet("record-history", "--ontology", ONT, "--input", "-", "--out", out, input=text)
    assert proc.returncode == 0, proc.stderr
    assert "no message for 1.7e+09 s before 1.7e+09 s (more than 600 s): a new run starts there" in proc.stderr
    assert "4 samples at 10 Hz from 2 run(s)" in proc.stderr


def test_a_log_time_beyond_the_bound_is_named(tmp_path, semnet):
    raw = tmp_path / "raw.mcap"
    with LogWriter(raw) as log:
        log.write("/rfid", 0, {"tags": [BLUE_BOX]})
        log.write("/rfid", 2**63 - 1, {"tags": [BLUE_BOX]})
    out = tmp_path / "h.mcap"
    proc = semnet("record-history", "--ontology", ONT, "--input", raw, "--out", out)
    assert_one_line_error(proc, str(raw), "/rfid at 9.22337e+09 s", "beyond the latest")
    assert not out.exists()


@settings(max_examples=200, deadline=None)
@given(st.lists(st.integers(0, 10**15), min_size=1, max_size=30), st.integers(1, 1000), st.integers(1, 5000))
def test_samples_are_bounded_by_the_gap_whatever_the_times(times, period, max_gap):
    """Never one sample per period through a gap: at most max_gap / period + 2 per message."""
    messages = [LogMessage("/rfid", t, {"tags": []}) for t in sorted(times)]
    samples = list(iter_samples(messages, period, max_gap))
    assert len(samples) <= len(messages) * (max_gap // period + 2)
    assert [m for s in samples for m in s.window] == messages  # nothing lost, in order
    for s in samples:  # each sample's window lies in its segment, at or before it
        assert all(m.t_ns <= s.t_ns for m in s.window)


# ----------------------------------------------------------------------------- MCAP and JSON


def _raw_mcap(path: Path, **writer_options) -> Path:
    with path.open("wb") as f:
        writer = Writer(f, **writer_options)
        writer.start()
        schema = writer.register_schema("s", "jsonschema", b"{}")
        channel = writer.register_channel("/rfid", "json", schema)
        for k in range(20):
            writer.add_message(channel, k * 100_000_000, json.dumps({"tags": [BLUE_BOX]}).encode(), k * 100_000_000)
        writer.finish()
    return path


@pytest.mark.parametrize(
    "options",
    [
        {"use_statistics": False},
        {"use_statistics": False, "index_types": IndexType.NONE, "repeat_channels": False, "repeat_schemas": False},
        {"use_chunking": False},
    ],
    ids=["no-statistics", "no-summary", "no-chunks"],
)
def test_logs_without_statistics_or_index_are_counted_and_read(tmp_path, semnet, options):
    raw = _raw_mcap(tmp_path / "raw.mcap", **options)
    proc = semnet("inspect", raw, "--json")
    assert proc.returncode == 0, proc.stderr
    info = json.loads(proc.stdout)
    assert info["messages"] == 20 and info["topics"]["/rfid"]["count"] == 20 and info["duration_s"] == 1.9
    proc = semnet("record-history", "--ontology", ONT, "--input", raw, "--out", tmp_path / "h.mcap")
    assert proc.returncode == 0 and "20 samples" in proc.stderr, proc.stderr


@pytest.mark.parametrize("where", [0.3, 0.45, 0.6])
def test_a_flipped_bit_in_a_compressed_chunk_is_one_line(tmp_path, semnet, where):
    raw = write_raw_log(tmp_path / "raw.mcap", ROOM_AND_SOFA, seconds=3.0)
    data = bytearray(raw.read_bytes())
    start = data.index(b"\x28\xb5\x2f\xfd")  # the first zstd frame: a chunk's compressed records
    data[start + int(where * 2000)] ^= 0x10
    raw.write_bytes(bytes(data))
    out = tmp_path / "h.mcap"
    proc = semnet("record-history", "--ontology", ONT, "--input", raw, "--out", out)
    assert_one_line_error(proc, str(raw))
    assert not out.exists() and not list(tmp_path.glob(".*part"))


def test_deeply_nested_json_is_one_line_in_a_log_and_skipped_on_stdin(tmp_path, semnet):
    raw = tmp_path / "raw.mcap"
    deep = "[" * 100_000 + "]" * 100_000
    with LogWriter(raw) as log:
        log.write("/rfid", 0, {"tags": [BLUE_BOX]})
        log.write_data("/rfid", 1, ('{"tags": ' + deep + "}").encode())
    proc = semnet("record-history", "--ontology", ONT, "--input", raw, "--out", tmp_path / "h.mcap")
    assert_one_line_error(proc, str(raw), "nested too deeply")
    line = '{"t": 0.1, "topic": "/rfid", "msg": {"tags": ' + deep + "}}\n"
    text = jsonl({"t": 0, "topic": "/rfid", "msg": {"tags": [BLUE_BOX]}}) + line
    proc = semnet("record-history", "--ontology", ONT, "--input", "-", "--out", tmp_path / "h.mcap", input=text)
    assert proc.returncode == 0 and "<stdin>:2: not a JSON line (nested too deeply); line skipped" in proc.stderr


def test_a_pipe_is_refused_as_a_log_and_read_once_as_yaml(tmp_path):
    """A FIFO: an MCAP log is read twice, so it is refused at once; YAML is read once, so it works."""
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    exe = [sys.executable, "-m", "semnet_cli.cli"]

    def run(*args: object) -> subprocess.CompletedProcess[str]:
        return subprocess.run([*exe, *map(str, args)], capture_output=True, text=True, cwd=ROOT, timeout=HANG_GUARD_S)

    for args in (
        ["inspect", fifo],
        ["record-history", "--ontology", ONT, "--input", fifo, "--out", tmp_path / "h.mcap"],
    ):
        assert_one_line_error(run(*args), "not a regular file (a pipe or a device)")

    def feed() -> None:
        with fifo.open("w") as f:
            f.write((ROOT / ONT).read_text())

    writer = threading.Thread(target=feed)
    writer.start()
    proc = run("validate", fifo)
    writer.join(timeout=HANG_GUARD_S)
    assert proc.returncode == 0 and "23 nodes" in proc.stdout, proc.stderr


def test_a_topic_name_that_is_not_utf8_is_one_line(tmp_path, semnet):
    raw = tmp_path / "raw.mcap"
    with raw.open("wb") as f:
        writer = Writer(f)
        writer.start()
        channel = writer.register_channel("/rfidX", "json", writer.register_schema("s", "jsonschema", b"{}"))
        writer.add_message(channel, 0, b'{"tags": []}', 0)
        writer.finish()
    raw.write_bytes(raw.read_bytes().replace(b"/rfidX", b"/rfid\xff"))
    assert_one_line_error(semnet("inspect", raw), str(raw), "corrupt MCAP file (UnicodeDecodeError")
    out = tmp_path / "h.mcap"
    assert_one_line_error(semnet("record-history", "--ontology", ONT, "-i", raw, "-o", out), "corrupt MCAP file")
    assert not out.exists()
