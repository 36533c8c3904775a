"""`make demo` end to end: demos/moving_object/run.sh with a fixed seed, and its targets.

Runs the real script (simulate -> record -> learn -> perform -> show -> report) once, then
checks the issue's targets from the report it wrote, and that the report's checker does
fail when a target is missed.
"""

from __future__ import annotations

import csv
import importlib.util
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml
from conftest import HANG_GUARD_S

pytestmark = pytest.mark.e2e

ROOT = Path(__file__).resolve().parent.parent
RUN = ROOT / "demos" / "moving_object" / "run.sh"
NINE = {"box", "box1", "blue", "movable_object", "green", "ball1", "red", "ball", "color"}


@pytest.fixture(scope="module")
def demo(tmp_path_factory) -> tuple[Path, Path, subprocess.CompletedProcess]:
    d = tmp_path_factory.mktemp("demo")
    out, report = d / "out", d / "report"
    bindir = Path(sys.executable).parent
    env = {
        **os.environ,
        "OUT": str(out),
        "REPORT": str(report),
        "SEED": "0",
        "SEMNET": str(bindir / "semnet"),
        "PYTHON": sys.executable,
        "PATH": f"{bindir}{os.pathsep}{os.environ.get('PATH', '')}",
    }
    proc = subprocess.run(["bash", str(RUN)], cwd=ROOT, env=env, capture_output=True, text=True, timeout=HANG_GUARD_S)
    return out, report, proc


def _summary(report: Path) -> dict:
    return json.loads((report / "summary.json").read_text())


def test_demo_runs_and_every_target_passes(demo):
    _, report, proc = demo
    assert proc.returncode == 0, proc.stderr[-3000:]
    summary = _summary(report)
    assert all(t["passed"] for t in summary["targets"]), summary["targets"]
    assert len(summary["targets"]) == 9
    ros2 = next(t for t in summary["targets"] if "ROS 2 bags" in t["target"])  # run.sh step 2c
    assert ros2["passed"] and summary["ros2"]["network_equal"]


def test_the_paper_is_learned_with_its_test_and_the_default_is_reported_beside_it(demo):
    out, report, _ = demo
    for network in ("network.yaml", "closed_loop/network.yaml", "ros2/network.yaml"):
        doc = yaml.safe_load((out / network).read_text())
        assert {c["learning"]["test"] for c in doc["contexts"].values()} == {"paper"}, network
    default = _summary(report)["default"]
    assert default["test"] == "effective" and set(default["kept"]) == NINE
    assert all(t["passed"] for t in default["targets"])
    assert default["situations"]["red-ball"]["triggered"] and not default["situations"]["no-object"]["triggered"]
    assert "## The default test beside the paper's" in (report / "report.md").read_text()


def test_learned_context_is_the_papers(demo):
    _, report, _ = demo
    s = _summary(report)
    assert (s["n_h"], s["n_l"]) == (40, 60)
    assert set(s["kept"]) == NINE
    assert abs(s["a_max"] - 0.8214) <= 0.02
    # weights follow eq. 2-3 and sum to 1; box and blue weigh the same (one tag gives both)
    assert sum(s["weights"].values()) == pytest.approx(1.0, abs=1e-6)
    assert s["weights"]["box"] == pytest.approx(s["weights"]["blue"], rel=1e-6)


def test_situations_trigger_as_the_paper_says(demo):
    _, report, _ = demo
    by = {x["situation"]: x for x in _summary(report)["situations"]}
    assert by["blue-box"]["triggered"] and by["blue-box"]["max_ratio"] == pytest.approx(1.0, abs=1e-6)
    assert by["red-ball"]["triggered"] and by["red-ball"]["max_ratio"] >= 0.6
    for name in ("red-only", "ball-only", "no-object"):
        assert not by[name]["triggered"] and by[name]["max_ratio"] < 0.6
    assert all(x["task_succeeded"] for n, x in by.items() if n != "no-object")


def test_energy_controls_generalisation(demo):
    _, report, _ = demo
    energy = _summary(report)["energy"]
    ratios = [e["red_ball_max_ratio"] for e in energy]
    assert [e["energy"] for e in energy] == [1, 2, 3, 4, 5, 6]
    assert ratios == sorted(ratios) and ratios[0] < 0.6 <= ratios[3]  # more energy, more generalisation


def test_report_files(demo):
    _, report, _ = demo
    for name in ("table1.md", "table1.csv", "situations.md", "situations.csv", "energy.csv", "report.md"):
        assert (report / name).stat().st_size > 100, name
    for name in ("energy.png", "fig2-history-network.png", "fig3-learned-network.png", "fig4-performing-red-ball.png"):
        assert (report / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", name
    assert (report / "fig3-learned-network.dot").read_text().count('"context:moving_object" --') == 9
    rows = list(csv.DictReader((report / "table1.csv").open()))
    assert len(rows) == 23 and rows[0]["node"] == "Living Room" and rows[0]["paper mu_H"] == "1.51"
    paper = [r["node"] for r in csv.DictReader((ROOT / "demos" / "moving_object" / "paper_table1.csv").open())]
    labels = yaml.safe_load((ROOT / "ontologies" / "apartment.yaml").read_text())["nodes"]
    assert [r["node"] for r in rows] == [labels[n].get("label", n) for n in paper]  # the paper's order
    assert {r["DF"] for r in rows} == {"98"}  # a whole number, as the paper prints it
    assert "| 98 |" in (report / "table1.md").read_text() and "98.000" not in (report / "table1.md").read_text()
    kept = {r["node"] for r in rows if r["kept"] == "True"}
    assert kept == {"Box", "Box1", "Blue", "Movable Obj.", "Green", "Ball1", "Red", "Ball", "Color"}


def test_report_fails_when_a_target_is_missed(demo, tmp_path: Path):
    out, _, _ = demo
    broken = tmp_path / "out"
    shutil.copytree(out, broken, ignore=shutil.ignore_patterns("*.mcap"))
    path = broken / "perform" / "red-only.json"
    data = json.loads(path.read_text())
    data["contexts"]["moving_object"]["triggered"] = True
    path.write_text(json.dumps(data))
    spec = importlib.util.spec_from_file_location("demo_report", ROOT / "demos" / "moving_object" / "report.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    assert module.main(["--out", str(broken), "--report", str(tmp_path / "report")]) == 1
    failed = [
        t["target"]
        for t in json.loads((tmp_path / "report" / "summary.json").read_text())["targets"]
        if not t["passed"]
    ]
    assert failed == ["red alone does not trigger"]


def test_report_has_both_behaviours_their_recognition_and_the_closed_loop(demo):
    _, report, _ = demo
    s = _summary(report)
    assert [c["name"] for c in s["contexts"]] == ["fetch_ball", "moving_object"]
    fetch, moving = s["contexts"]
    assert (
        fetch["weights"]["ball1"] > fetch["weights"].get("box1", 0)
        and moving["weights"]["box1"] > moving["weights"]["ball1"]
    )
    by = {r["situation"]: r for r in s["recognition"]}
    assert {seg["context"] for seg in by["red-ball"]["segments"]} <= {"fetch_ball", "moving_object"} and by["red-ball"][
        "segments"
    ]
    assert by["no-object"]["segments"] == []
    runs = {run["situation"]: run for run in s["closed_loop"]}
    assert set(runs) == {"blue-box", "ball-in-bed-room", "red-ball"}
    assert runs["blue-box"]["task"] == "moving-object" and runs["ball-in-bed-room"]["task"] == "fetch-ball"
    # seed 0: all three succeed; PSL ticks at 10 Hz from t = 0 to the success, both included
    done = {name: (run["succeeded"], run["success_s"], run["ticks"]) for name, run in runs.items()}
    assert done == {"blue-box": (True, 31.3, 314), "ball-in-bed-room": (True, 24.1, 242), "red-ball": (True, 33.2, 333)}
    assert "Closed loop (seed" in (report / "report.md").read_text()
