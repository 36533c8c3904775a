"""Outputs (docs/model.md §8, "Atomic writes"): never over an input, whatever the spelling or
--replace; the umask respected; a folder or an unwritable place a one-line error with nothing
left behind; two learn runs adding contexts to one network both kept (the lock)."""

from __future__ import annotations

import errno
import hashlib
import os
import shutil
import stat
import tempfile
import threading
from pathlib import Path

import pytest
import yaml
from conftest import ONTOLOGY, ROOT, assert_one_line_error

from semnet_cli.core.statistics import LearnSettings
from semnet_cli.pipelines.learn import learn_network

WORLD = ROOT / "demos" / "moving_object" / "world.yaml"


@pytest.fixture
def files(tmp_path, steady_workflow) -> dict[str, Path]:
    """Copies of every kind of input, so that a failure here can destroy nothing shared."""
    (tmp_path / "w" / "demos" / "moving_object").mkdir(parents=True)
    (tmp_path / "w" / "ontologies").mkdir()
    shutil.copy(ONTOLOGY, tmp_path / "w" / "ontologies" / "apartment.yaml")
    shutil.copy(WORLD, tmp_path / "w" / "demos" / "moving_object" / "world.yaml")
    (tmp_path / "tags.yaml").write_text('tags:\n  "E200-9999": [box]\n')
    out = {
        "ont": tmp_path / "w" / "ontologies" / "apartment.yaml",
        "tags": tmp_path / "tags.yaml",
        "world": tmp_path / "w" / "demos" / "moving_object" / "world.yaml",
        "world_ontology": tmp_path / "w" / "demos" / "moving_object" / ".." / ".." / "ontologies" / "apartment.yaml",
    }
    for name, source in (
        ("raw", steady_workflow.raw_demo),
        ("history", steady_workflow.history),
        ("demo", steady_workflow.demo),
        ("net", steady_workflow.network),
    ):
        out[name] = tmp_path / source.name
        shutil.copy(source, out[name])
    return out


COMMANDS = {
    "record-history": (
        ["record-history", "--ontology", "{ont}", "--tags", "{tags}", "--input", "{raw}"],
        ["ont", "tags", "raw"],
    ),
    "record-demo": (["record-demo", "--ontology", "{ont}", "--behavior", "b", "--input", "{raw}"], ["ont", "raw"]),
    "learn --replace": (
        ["learn", "--ontology", "{ont}", "--history", "{history}", "--demo", "{demo}", "--replace"],
        ["ont", "history", "demo"],
    ),
    "perform": (["perform", "--network", "{net}", "--input", "{raw}"], ["net", "raw"]),
    "perform --sim": (
        ["perform", "--network", "{net}", "--sim", "{world}", "--situation", "red-ball", "--max-duration", "1"],
        ["net", "world", "world_ontology"],
    ),
    "simulate": (
        ["simulate", "--world", "{world}", "--script", "explore", "--duration", "1"],
        ["world", "world_ontology"],
    ),
    "show": (["show", "{net}", "--activation", "{history}"], ["net", "history"]),
}
SPELLINGS = ["same", "dotted", "relative-vs-absolute", "symlink", "hardlink"]


def _spell(target: Path, spelling: str, tmp_path: Path) -> tuple[str, Path | None]:
    """``target`` spelt another way; also the path to give as the input instead (or None)."""
    real = Path(os.path.realpath(target))
    if spelling == "same":
        return str(target), None
    if spelling == "dotted":
        (real.parent / "sub").mkdir(exist_ok=True)
        return str(real.parent / "sub" / ".." / real.name), None
    if spelling == "relative-vs-absolute":
        return str(real), Path(os.path.relpath(real, ROOT))
    link = tmp_path / f"other-{spelling}{real.suffix}"
    if spelling == "symlink":
        link.symlink_to(real)
    else:
        os.link(real, link)
    return str(link), None


def _digests(paths) -> dict[Path, str]:
    return {Path(os.path.realpath(p)): hashlib.sha256(Path(p).read_bytes()).hexdigest() for p in paths}


@pytest.mark.parametrize("spelling", SPELLINGS)
@pytest.mark.parametrize(
    ("command", "role"), [(command, role) for command, (_, roles) in COMMANDS.items() for role in roles]
)
def test_an_output_is_never_an_input(files, tmp_path, semnet, command, role, spelling):
    args, _ = COMMANDS[command]
    out, instead = _spell(files[role], spelling, tmp_path)
    given = dict(files)
    if instead is not None:
        given[role] = instead
    before = _digests(files.values())
    proc = semnet(*(a.format(**{k: str(v) for k, v in given.items()}) for a in args), "--out", out)
    assert_one_line_error(proc, "this output is an input of the command")
    assert _digests(files.values()) == before
    assert not [p for p in tmp_path.rglob("*.part*")]


def test_learn_adding_to_its_own_network_is_not_an_overwrite(files, semnet):
    """The one output that is read too: the network learn adds contexts to."""
    args = ["learn", "--ontology", files["ont"], "--history", files["history"], "--demo", files["demo"]]
    proc = semnet(*args, "--out", files["net"])
    assert proc.returncode == 0, proc.stderr
    assert "replaced the existing context 'moving_object'" in proc.stderr


@pytest.mark.parametrize("umask", [0o022, 0o077, 0o002])
def test_outputs_respect_the_umask(files, tmp_path, semnet, umask):
    old = os.umask(umask)
    try:
        outs = {
            "log": (["record-history", "--ontology", files["ont"], "--input", files["raw"]], tmp_path / "h.mcap"),
            "network": (
                ["learn", "--ontology", files["ont"], "--history", files["history"], "--demo", files["demo"]],
                tmp_path / "n.yaml",
            ),
            "figure": (["show", files["net"]], tmp_path / "n.dot"),
        }
        for args, out in outs.values():
            semnet(*args, "--out", out, check=True)
            assert stat.S_IMODE(out.stat().st_mode) == 0o666 & ~umask, (out, oct(out.stat().st_mode))
    finally:
        os.umask(old)


@pytest.mark.parametrize(
    "args",
    [
        ["record-history", "--ontology", "{ont}", "--input", "{raw}"],
        ["learn", "--ontology", "{ont}", "--history", "{history}", "--demo", "{demo}", "--replace"],
        ["perform", "--network", "{net}", "--input", "{raw}"],
        ["simulate", "--world", "{world}", "--script", "explore", "--duration", "1"],
        ["show", "{net}"],
    ],
    ids=lambda a: a[0],
)
@pytest.mark.parametrize("trouble", ["folder", "device", "read-only", "full disk"])
def test_an_unwritable_output_is_one_line_and_leaves_nothing(files, tmp_path, semnet, monkeypatch, args, trouble):
    args = [a.format(**{k: str(v) for k, v in files.items()}) for a in args]
    out = tmp_path / "out" / ("fig.dot" if args[0] == "show" else "x.mcap")
    expected = {
        "folder": "is a folder",
        "device": "is not a regular file",
        "read-only": "read-only file system",
        "full disk": "no space left",
    }[trouble]
    if trouble == "folder":
        out.mkdir(parents=True)
    elif trouble == "device":
        out = out.parent / f"null{out.suffix}"
        out.parent.mkdir()
        out.symlink_to("/dev/null")
    elif trouble == "read-only":  # as root, a chmod would not stop the write: fail where the OS would
        real = tempfile.mkstemp

        def mkstemp(*a, **k):
            raise OSError(errno.EROFS, "Read-only file system", str(out.parent))

        monkeypatch.setattr(tempfile, "mkstemp", mkstemp)
        assert real is not mkstemp
    else:
        real_replace = os.replace

        def replace(src, dst):
            raise OSError(errno.ENOSPC, "No space left on device")

        monkeypatch.setattr(os, "replace", replace)
        assert real_replace is not replace
    proc = semnet(*args, "--out", out)
    assert_one_line_error(proc, str(out), expected)
    assert not [p for p in tmp_path.rglob("*.part*")]
    assert trouble in ("folder", "device") or not out.exists()
    assert Path("/dev/null").is_char_device()


def test_two_learn_runs_into_one_network_keep_both_contexts(files, tmp_path, semnet):
    """Both add to the same file at once: the lock makes the second wait and add to the first's."""
    net = tmp_path / "shared.yaml"
    demo2 = tmp_path / "demo2.mcap"
    semnet("record-demo", "--ontology", files["ont"], "-b", "other", "-i", files["raw"], "-o", demo2, check=True)
    errors: list[BaseException] = []

    def learn(demo: Path) -> None:
        try:
            learn_network(files["ont"], [str(files["history"])], [str(demo)], net, LearnSettings())
        except BaseException as exc:  # reported below
            errors.append(exc)

    threads = [threading.Thread(target=learn, args=(d,)) for d in (files["demo"], demo2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors, errors
    assert sorted(yaml.safe_load(net.read_text())["contexts"]) == ["moving_object", "other"]
    assert sorted(p.name for p in tmp_path.glob(".*")) == []  # no lock file, no temporary file left
