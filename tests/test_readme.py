"""README.md's shell blocks run as written: every ```sh and ```bash block, copied from the
README, run with ``bash -euo pipefail`` in a folder that looks like the repository's root
(``ontologies/`` and ``demos/``), with the installed semnet (and the venv's ``python``,
``dask``, ``rosbags-convert``) on PATH. The blocks of one section run in order in one folder
(a later block may use an earlier one's files), and each must exit 0 and leave no process
running. A block that cannot run here (it runs the test suite itself, installs a system
package, or needs a robot) is fenced ```sh manual; :data:`MANUAL` lists every such block,
and no other block is left out."""

from __future__ import annotations

import contextlib
import json
import os
import re
import signal
import socket
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import pytest
from conftest import HANG_GUARD_S, ROOT

pytestmark = pytest.mark.e2e

README = (ROOT / "README.md").read_text()
SHELLS = ("sh", "bash")
MANUAL_MARK = "manual"

#: The blocks not run here, by (section heading, block number in it), and why.
MANUAL = {
    ("On a fresh machine", 0): "make demo and make test: the test suite itself (demo scripts: test_demo_e2e.py)",
    ("A large ontology: WordNet", 0): "installs a system package as root, then benchmarks all of WordNet",
    ("On the robot", 0): "installs and starts foxglove_bridge on a ROS 2 robot",
    ("On the robot", 1): "drives a robot at ws://ROBOT:8765 (the next block serves the simulator instead)",
}


@dataclass(frozen=True)
class Block:
    """One fenced shell block of README.md: its section, its number there, its info words, its text."""

    section: str
    number: int
    info: tuple[str, ...]
    text: str

    @property
    def manual(self) -> bool:
        return MANUAL_MARK in self.info[1:]


def shell_blocks(text: str) -> list[Block]:
    """Every fenced block whose info string starts with sh or bash, by the ``## `` section it is in."""
    blocks: list[Block] = []
    section, counts = "", dict[str, int]()
    fence: tuple[str, ...] | None = None
    body: list[str] = []
    for line in text.splitlines(keepends=True):
        if fence is None and line.startswith("## "):
            section = line[3:].strip()
        elif fence is None and line.startswith("```"):
            fence, body = tuple(line[3:].split()), []
        elif fence is not None and line.rstrip() == "```":
            if fence and fence[0] in SHELLS:
                number = counts.get(section, 0)
                counts[section] = number + 1
                blocks.append(Block(section, number, fence, "".join(body)))
            fence = None
        elif fence is not None:
            body.append(line)
    assert fence is None, "README.md ends inside a fenced block"
    return blocks


BLOCKS = shell_blocks(README)
SECTIONS = list(dict.fromkeys(b.section for b in BLOCKS if not b.manual))


@pytest.fixture
def root_like(tmp_path: Path) -> Path:
    for name in ("ontologies", "demos"):
        (tmp_path / name).symlink_to(ROOT / name)
    return tmp_path


@dataclass(frozen=True)
class Ran:
    returncode: int
    stdout: str
    stderr: str
    left_running: str  #: the processes the script left running (``ps`` lines), if any


#: How long a script's last processes may take to exit after the script (a process pool's
#: resource tracker ends when its last user has ended).
SETTLE_S = 10.0


def run(script: str, cwd: Path) -> Ran:
    """Run ``script`` in a process group of its own; end whatever it left running (and say so).

    The output goes to files, not pipes: a process the script left running keeps a pipe
    open, and reading it to its end would wait for that process."""
    env = {**os.environ, "PATH": f"{Path(sys.executable).parent}{os.pathsep}{os.environ.get('PATH', '')}"}
    with tempfile.TemporaryFile("w+") as stdout, tempfile.TemporaryFile("w+") as stderr:
        proc = subprocess.Popen(
            ["bash", "-euo", "pipefail", "-c", script],
            cwd=cwd,
            env=env,
            stdin=subprocess.DEVNULL,
            stdout=stdout,
            stderr=stderr,
            start_new_session=True,
        )
        try:
            proc.wait(timeout=HANG_GUARD_S)
        finally:
            left_running = _end_group(proc.pid)
            if proc.poll() is None:
                proc.kill()
                proc.wait()
        stdout.seek(0)
        stderr.seek(0)
        return Ran(proc.returncode, stdout.read(), stderr.read(), left_running)


def _group(pgid: int) -> list[str]:
    """The live (not zombie) processes of process group ``pgid``, as ``pid args`` lines."""
    listing = subprocess.run(["ps", "-eo", "pgid=,pid=,stat=,args="], capture_output=True, text=True, check=True)
    rows = (line.split(None, 3) for line in listing.stdout.splitlines())
    return [f"{row[1]} {row[3] if len(row) > 3 else ''}" for row in rows if row[0] == str(pgid) and "Z" not in row[2]]


def _end_group(pgid: int) -> str:
    """The processes of the script's group still running after :data:`SETTLE_S` (then ended)."""
    deadline = time.monotonic() + SETTLE_S
    while (left := _group(pgid)) and time.monotonic() < deadline:
        time.sleep(0.2)
    if left:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(pgid, signal.SIGKILL)
    return "\n".join(left)


def check_workflow(ran: Ran, root: Path) -> None:
    summary = json.loads(ran.stdout[ran.stdout.index('{\n  "samples"') :])
    report = summary["contexts"]["moving_object"]
    assert (round(report["a_max"], 4), round(report["max_activation"], 4)) == (0.8211, 0.5013)
    assert (f"{report['max_ratio']:.3f}", report["first_trigger_s"], summary["samples"]) == ("0.610", 11.0, 48)
    assert f"{report['active_fraction']:.0%}" == "77%" and report["triggered"]
    actions = {k: f"{v:.0%}" for k, v in summary["actions"].items() if k != "predictions"}
    assert actions == {"psl": "52%", "most_frequent": "64%", "markov_event": "49%", "markov_action": "69%"}
    assert "40 samples at 1 Hz" in ran.stderr and "60 samples at 1 Hz" in ran.stderr


def check_bags(ran: Ran, root: Path) -> None:
    bags = root / "out" / "bags"
    assert (bags / "tour" / "metadata.yaml").is_file() and (bags / "test_run.bag").is_file()
    assert re.search(r"/rfid +std_msgs/msg/String +cdr .* rfid", ran.stdout)  # inspect of the ROS 2 tour
    # perform on the ROS 1 bag: the red ball at the paper's 61.0 %; on the custom message's bag
    # the blue box read at -35 dBm, rescaled from [-80, -30] dBm, is a stimulus of 0.9: 90.0 %
    ratios = re.findall(r"^moving_object +0\.6 +([0-9.]+)% +yes", ran.stdout, re.M)
    assert ratios == ["61.0", "90.0"], ran.stdout
    assert re.search(r"/reader/tags +acme_msgs/msg/TagReads +cdr +300 .* rfid", ran.stdout)
    assert (bags / "fig.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def check_closed_loop(ran: Ran, root: Path) -> None:
    result = json.loads(ran.stdout[ran.stdout.index('{\n  "world"') :])  # after learn's Table 1
    assert (result["succeeded"], result["success_s"]) == (True, 31.3)
    assert (root / "out" / "closed_loop" / "run.mcap").exists()


def check_scaling(ran: Ran, root: Path) -> None:
    sessions = sorted(p.relative_to(root / "out" / "sessions").as_posix() for p in root.glob("out/sessions/*/*"))
    assert sessions == [
        "demo/robot1-demo1.mcap",
        "demo/robot2-demo1.mcap",
        "history/robot1-day1.mcap",
        "history/robot2-day1.mcap",
    ]
    assert "wrote out/fleet-net.yaml: 1 context(s): moving_object" in ran.stderr
    # every address the scheduler, the nanny and the worker listened on is on loopback
    listened = re.findall(
        r"(?:Scheduler at|dashboard at|Start Nanny at|Listening to): +'?(?:\w+://)?([^:/' ]+):(\d+)", ran.stderr
    )
    assert {host for host, _ in listened} == {"127.0.0.1"} and len(listened) >= 4, listened
    scheduler = re.search(r"Scheduler at: +tcp://127\.0\.0\.1:(\d+)", ran.stderr)
    assert scheduler is not None
    with pytest.raises(OSError), socket.create_connection(("127.0.0.1", int(scheduler[1])), timeout=5):
        pass  # the block stopped the scheduler


#: What each section's blocks must also have done, beyond exiting 0.
CHECKS: dict[str, Callable[[Ran, Path], None]] = {
    "The workflow": check_workflow,
    "Your robot's bags": check_bags,
    "Low-level control: PSL, and the robot in closed loop": check_closed_loop,
    "Scaling out: a fleet's logs, a Dask cluster": check_scaling,
}


def test_only_the_listed_blocks_are_left_out() -> None:
    marked = {(b.section, b.number) for b in BLOCKS if b.manual}
    assert marked == set(MANUAL)
    assert all(set(b.info[1:]) <= {MANUAL_MARK} for b in BLOCKS), [b.info for b in BLOCKS]
    assert set(CHECKS) <= set(SECTIONS)
    assert len(BLOCKS) - len(MANUAL) >= 6  # the sections above, and the PATH line of the set-up


@pytest.mark.slow
@pytest.mark.parametrize("section", SECTIONS)
def test_the_blocks_of_a_section_run_as_written(section: str, root_like: Path) -> None:
    stdout, stderr = "", ""
    for block in (b for b in BLOCKS if b.section == section and not b.manual):
        ran = run(block.text, root_like)
        assert ran.returncode == 0, f"block {block.number} of {section!r}:\n{ran.stderr[-3000:]}"
        assert not ran.left_running, f"block {block.number} of {section!r} left running:\n{ran.left_running}"
        stdout, stderr = stdout + ran.stdout, stderr + ran.stderr
    # every output is under out/, which make clean removes
    assert {p.name for p in root_like.iterdir()} <= {"ontologies", "demos", "out"}, sorted(root_like.iterdir())
    check = CHECKS.get(section)
    if check is not None:
        check(Ran(0, stdout, stderr, ""), root_like)


def test_readme_gives_no_count_of_tests() -> None:
    """A count of tests is true for one commit only: pytest prints it."""
    assert not re.search(r"\b\d+ tests\b", README), re.findall(r".{40}\b\d+ tests\b", README)


@pytest.mark.slow
def test_a_block_that_leaves_a_process_running_is_caught(tmp_path: Path) -> None:
    ran = run("sleep 300 &", tmp_path)
    assert ran.returncode == 0 and "sleep 300" in ran.left_running


@pytest.mark.slow
def test_the_library_sizes_are_those_the_closed_loop_bench_learns(tmp_path: Path) -> None:
    """README's PSL library sizes are counts, the same on every machine: the test learns the
    bench's networks (bench/bench_closedloop.py, without its closed-loop runs) and compares."""
    sys.path.insert(0, str(ROOT / "bench"))
    import bench_closedloop

    from semnet_cli.core.network_file import load_network

    row = re.search(r"^\| library size \(hypotheses\); normal state: (\d+) \| \| (\d+) \| (\d+) \|$", README, re.M)
    assert row is not None, "README's closed-loop table has no library-size row"
    paths = bench_closedloop.build_networks(
        tmp_path, bench_closedloop.DEMOS, None, 0, {"both": ("moving_object", "fetch_ball")}
    )
    network = load_network(paths["both"])
    sizes = {name: ctx.psl["hypotheses"] for name, ctx in network.contexts.items() if ctx.psl}
    normal = (network.low_level or {})["normal"]["hypotheses"]
    assert (normal, sizes["moving_object"], sizes["fetch_ball"]) == tuple(int(x) for x in row.groups())


def test_no_install_line_names_another_projects_package() -> None:
    """ "semnet" on PyPI is another project: the distribution is semnet-lfd, and an extra is
    installed from the checkout. No README, doc or message says pip install 'semnet[...]'."""
    import tomllib

    assert tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["name"] == "semnet-lfd"
    texts = [ROOT / "README.md", *ROOT.glob("docs/*.md"), *ROOT.glob("semnet_cli/**/*.py"), *ROOT.glob("bench/*.py")]
    named = [
        str(p.relative_to(ROOT)) for p in texts if re.search(r"install\s+['\"]?semnet(\[|['\"\s]|$)", p.read_text())
    ]
    assert not named, named
