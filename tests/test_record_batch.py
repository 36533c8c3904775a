"""record-history / record-demo --out-dir: one session per input (globs and @LIST files),
in parallel, each the same bytes as recorded alone; names that cannot collide; outputs
never inputs; a bad input named."""

from __future__ import annotations

from pathlib import Path

import pytest
from conftest import run_semnet
from rawlogs import BLUE_BOX, ROOM_AND_SOFA, write_raw_log

from semnet_cli.errors import SemnetError
from semnet_cli.pipelines.inputs import expand_inputs
from semnet_cli.pipelines.record import session_names
from semnet_cli.pipelines.sessions import read_session

ONTOLOGY = "ontologies/apartment.yaml"


def _raw_logs(tmp_path: Path) -> list[Path]:
    """Four raw logs, two of them of the same name in two robots' folders."""
    logs = []
    for k, name in enumerate(["robot1/day1.mcap", "robot2/day1.mcap", "robot2/day2.mcap", "robot1/day3.mcap"]):
        path = tmp_path / "raw" / name
        path.parent.mkdir(parents=True, exist_ok=True)
        logs.append(write_raw_log(path, ROOM_AND_SOFA + ([BLUE_BOX] if k % 2 else []), seconds=2.0 + k))
    return logs


def test_each_input_becomes_the_session_it_would_be_alone(tmp_path: Path) -> None:
    logs = _raw_logs(tmp_path)
    out = tmp_path / "sessions"
    result = run_semnet(
        "record-history", "--ontology", ONTOLOGY, "--rate", "2", "--input", str(tmp_path / "raw" / "*" / "*.mcap"),
        "--out-dir", out, "--jobs", "2",
    )  # fmt: skip
    assert result.returncode == 0, result.stderr
    assert "wrote 4 history session(s)" in result.stderr
    names = sorted(p.name for p in out.iterdir())
    assert names == ["robot1-day1.mcap", "robot1-day3.mcap", "robot2-day1.mcap", "robot2-day2.mcap"]
    for raw in logs:
        alone = tmp_path / "alone.mcap"
        single = run_semnet("record-history", "--ontology", ONTOLOGY, "--rate", "2", "--input", raw, "--out", alone)
        assert single.returncode == 0, single.stderr
        name = f"{raw.parent.name}-{raw.stem}.mcap"
        assert (out / name).read_bytes() == alone.read_bytes(), name


def test_a_list_file_names_inputs_from_its_own_folder_and_demos_get_their_behaviour(tmp_path: Path) -> None:
    _raw_logs(tmp_path)
    listing = tmp_path / "raw" / "list.txt"
    listing.write_text("# two of them\nrobot2/day2.mcap\n\nrobot1/day3.mcap\n")
    out = tmp_path / "demos"
    result = run_semnet(
        "record-demo", "--ontology", ONTOLOGY, "--behavior", "fetch", "--input", f"@{listing}", "--out-dir", out,
        "--quiet",
    )  # fmt: skip
    assert result.returncode == 0, result.stderr
    assert result.stderr == ""  # --quiet: no summary line
    assert sorted(p.name for p in out.iterdir()) == ["day2.mcap", "day3.mcap"]  # no shared name: the inputs' names
    for name in ("day2.mcap", "day3.mcap"):
        info = read_session(out / name)
        assert (info.kind, info.behavior) == ("demonstration", "fetch")


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["--out", "x.mcap"], "not both"),
        (["--jobs", "0"], "--jobs must be at least 1"),
    ],
)
def test_bad_batch_options_are_one_line_errors(tmp_path: Path, extra: list[str], message: str) -> None:
    _raw_logs(tmp_path)
    result = run_semnet(
        "record-history", "--ontology", ONTOLOGY, "--input", tmp_path / "raw" / "robot1" / "day1.mcap",
        "--out-dir", tmp_path / "o", *extra,
    )  # fmt: skip
    assert result.returncode == 2 and message in result.stderr and result.stderr.count("\n") == 1


def test_jobs_without_out_dir_is_refused_and_quiet_is_quiet(tmp_path: Path) -> None:
    logs = _raw_logs(tmp_path)
    args = ["record-history", "--ontology", ONTOLOGY, "--input", logs[0], "--out", tmp_path / "h.mcap"]
    refused = run_semnet(*args, "--jobs", "2")
    assert refused.returncode == 2 and "needs --out-dir" in refused.stderr and not (tmp_path / "h.mcap").exists()
    quiet = run_semnet(*args, "--quiet")
    assert quiet.returncode == 0 and quiet.stderr == "" and (tmp_path / "h.mcap").exists()


def test_an_output_that_would_be_an_input_is_refused_before_anything_is_written(tmp_path: Path) -> None:
    logs = _raw_logs(tmp_path)
    before = logs[2].read_bytes()
    result = run_semnet(
        "record-history",
        "--ontology",
        ONTOLOGY,
        "--input",
        logs[2],
        "--input",
        logs[3],
        "--out-dir",
        logs[2].parent,
    )  # fmt: skip  (robot2/day2.mcap would be written over itself)
    assert result.returncode == 2 and "is an input" in result.stderr
    assert logs[2].read_bytes() == before and not (logs[2].parent / "day3.mcap").exists()


def test_a_bad_input_fails_the_batch_with_its_name_and_leaves_no_part_of_its_session(tmp_path: Path) -> None:
    logs = _raw_logs(tmp_path)
    bad = tmp_path / "raw" / "broken.mcap"
    bad.write_bytes(b"not an mcap file")
    out = tmp_path / "s"
    result = run_semnet(
        "record-history", "--ontology", ONTOLOGY, "--input", logs[3], "--input", bad, "--out-dir", out, "--jobs", "2"
    )
    assert result.returncode == 2 and "broken.mcap" in result.stderr and result.stderr.count("\n") == 1
    assert not (out / "broken.mcap").exists() and not [p for p in out.iterdir() if p.name.startswith(".")]


def test_globs_and_names(tmp_path: Path) -> None:
    with pytest.raises(SemnetError, match="no file matches"):
        expand_inputs([str(tmp_path / "*.mcap")])
    with pytest.raises(SemnetError, match="cannot read this input list"):
        expand_inputs([f"@{tmp_path / 'missing.txt'}"])
    assert expand_inputs(["-", "a.mcap"]) == ["-", "a.mcap"]
    assert session_names(["a/x.mcap", "b/y.db3", "c/bag2"]) == ["x.mcap", "y.mcap", "bag2.mcap"]
    assert session_names(["/r/a/x.mcap", "/r/b/x.mcap"]) == ["a-x.mcap", "b-x.mcap"]
    with pytest.raises(SemnetError, match="given twice"):
        session_names(["/r/a/x.mcap", "/r/a/x.mcap"])


def test_learn_takes_the_sessions_of_a_batch_by_glob_and_list(tmp_path: Path) -> None:
    logs = _raw_logs(tmp_path)
    for kind, extra, raws in (("history", [], logs[::2]), ("demo", ["--behavior", "fetch"], logs[1::2])):
        args = [f"record-{kind}", "--ontology", ONTOLOGY, "--rate", "2", *extra, "--out-dir", tmp_path / kind]
        assert run_semnet(*args, *[a for r in raws for a in ("--input", r)]).returncode == 0
    listing = tmp_path / "demo" / "list.txt"
    listing.write_text("".join(f"{p.name}\n" for p in sorted((tmp_path / "demo").glob("*.mcap"))))
    by_pattern = run_semnet(
        "learn", "--ontology", ONTOLOGY, "--history", tmp_path / "history" / "*.mcap", "--demo", f"@{listing}",
        "--out", tmp_path / "a.yaml",
    )  # fmt: skip
    assert by_pattern.returncode == 0, by_pattern.stderr
    history = sorted((tmp_path / "history").glob("*.mcap"))
    demos = sorted((tmp_path / "demo").glob("*.mcap"))
    spelled = run_semnet(
        "learn", "--ontology", ONTOLOGY, *[a for h in history for a in ("--history", h)],
        *[a for d in demos for a in ("--demo", d)], "--out", tmp_path / "b.yaml",
    )  # fmt: skip
    assert spelled.returncode == 0, spelled.stderr
    assert (tmp_path / "a.yaml").read_bytes() == (tmp_path / "b.yaml").read_bytes()
