"""Negation and quantity (docs/model.md §9): learned inhibitors, ``inhibits`` links, network
format 2 beside format 1, counts in a class node, and how ``show`` draws inhibitors."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from rawlogs import write_raw_log

from semnet_cli.core.activation import ActivationEngine, SparseActivation, inhibit
from semnet_cli.core.inhibition import inhibitor_weights, inhibitors_enabled
from semnet_cli.core.learner import ContextLearner
from semnet_cli.core.network_file import load_network
from semnet_cli.core.ontology_file import load_ontology, ontology_from_dict
from semnet_cli.core.quantity import class_counts
from semnet_cli.core.statistics import PhaseSummary
from semnet_cli.errors import SemnetError
from semnet_cli.io.yamlfile import dump_yaml

KITCHEN = "demos/negation/ontology.yaml"
FIXTURE_V1 = Path("tests/data/network-v1.yaml")


def one_line_error(proc, *fragments: str) -> str:
    assert proc.returncode == 2, (proc.returncode, proc.stdout, proc.stderr)
    lines = [ln for ln in proc.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith("semnet: error: "), proc.stderr
    for fragment in fragments:
        assert fragment in lines[0], (fragment, lines[0])
    return lines[0]


# ------------------------------------------------------------------ learned inhibitors


def _negation_phases() -> tuple[list[dict[str, float]], list[dict[str, float]]]:
    """History: a person at 0.8 in 30 of 40 samples, no cup; demonstration: a cup, nobody."""
    history = [{"person1": 0.8}] * 30 + [{}] * 10
    demo = [{"cup1": 1.0}] * 60
    return history, demo


def test_the_paper_method_gives_the_absent_person_weight_zero_and_ignores_it():
    ontology = load_ontology(KITCHEN)
    learner = ContextLearner(ontology, test="paper").fit(*_negation_phases())
    context = learner.contexts_["context"]
    assert context.inhibitors is None
    row = {r.node: r for r in context.rows}["person1"]
    assert row.kept and row.weight == 0.0  # significant, but equation 2 gives mu_L N_L / P = 0
    assert learner.ratio({"cup1": 1.0})["context"] == 1.0
    assert learner.ratio({"cup1": 1.0, "person1": 0.8})["context"] == 1.0  # the person changes nothing
    assert learner.network_.format_version == 1


def test_inhibitor_weight_and_ratios_by_hand():
    """A_max = 1 (cup1 alone, weight 1); typical history activation of person1 = 0.8 (mean
    0.6 over 40 samples, active in 30); so v = A_max / 0.8 = 1.25 and
    A_c = max(0, a_cup - 1.25 a_person)."""
    ontology = load_ontology(KITCHEN)
    learner = ContextLearner(ontology, test="welch").fit(*_negation_phases())
    context = learner.contexts_["context"]
    assert context.weights == {"cup1": 1.0} and context.a_max == 1.0
    assert context.inhibitors == pytest.approx({"person1": 1.25})
    ratio = learner.ratio
    assert ratio({"cup1": 1.0})["context"] == 1.0  # the demonstrated situation still scores 1
    assert ratio({"cup1": 1.0, "person1": 0.8})["context"] == pytest.approx(
        0.0, abs=1e-12
    )  # typical level: all of A_max
    assert ratio({"cup1": 1.0, "person1": 0.4})["context"] == pytest.approx(0.5)  # half of it
    assert ratio({"cup1": 1.0, "person1": 0.2})["context"] == pytest.approx(0.75)
    assert learner.network_.format_version == 2


def test_the_default_test_learns_an_inhibitor_from_a_fall_past_its_floors():
    """``--test effective`` keeps rises only; a significant fall past the effect floors, of a
    node never active in a demonstration, is its inhibitor. A person who comes and goes
    (6 samples at 0.8, 2 away, ten times) is a real fall; one who sat once, in a single
    block of 30 samples, is about one independent observation, and is no inhibitor."""
    ontology = load_ontology(KITCHEN)
    demo = [{"cup1": 1.0}] * 60
    coming_and_going = ([{"person1": 0.8}] * 6 + [{}] * 2) * 10
    context = ContextLearner(ontology).fit(coming_and_going, demo).contexts_["context"]
    row = next(r for r in context.rows if r.node == "person1")
    assert not row.kept and row.direction == -1
    assert context.inhibitors == pytest.approx({"person1": context.a_max / 0.8})
    one_block = [{"person1": 0.8}] * 30 + [{}] * 10
    assert ContextLearner(ontology).fit(one_block, demo).contexts_["context"].inhibitors == {}


@pytest.mark.parametrize(
    ("mode", "test", "on"),
    [("auto", "paper", False), ("auto", "welch", True), ("auto", "student", True), ("on", "paper", True),
     ("off", "welch", False), (True, "paper", True), (False, "welch", False)],
)  # fmt: skip
def test_inhibitors_auto_is_off_for_the_paper_test_only(mode, test, on):
    assert inhibitors_enabled(mode, test) is on
    ontology = load_ontology(KITCHEN)
    context = ContextLearner(ontology, test=test, inhibitors=mode).fit(*_negation_phases()).contexts_["context"]
    assert (context.inhibitors is not None) is on


def test_a_bad_inhibitors_mode_is_an_error():
    with pytest.raises(SemnetError, match="--inhibitors must be one of auto, on, off"):
        ContextLearner(load_ontology(KITCHEN), inhibitors="sometimes").fit(*_negation_phases())


def test_a_node_active_in_the_demonstrations_is_never_an_inhibitor():
    """Only a node absent from every demonstration sample inhibits: one that merely fell is not."""
    ontology = load_ontology(KITCHEN)
    history = [{"person1": 1.0}] * 40
    demo = [{"cup1": 1.0, "person1": 0.1}] * 59 + [{"cup1": 1.0, "person1": 0.2}]
    context = ContextLearner(ontology, test="welch").fit(history, demo).contexts_["context"]
    assert {r.node: r for r in context.rows}["person1"].kept
    assert context.inhibitors == {}


def _summary(values: np.ndarray) -> PhaseSummary:
    n = values.shape[0]
    return PhaseSummary(
        n, values.mean(axis=0), values.std(axis=0, ddof=1), (values > 0).sum(axis=0), values.max(axis=0)
    )


@settings(max_examples=60, deadline=None)
@given(
    st.lists(st.floats(0.05, 1.0), min_size=3, max_size=3),
    st.integers(2, 30),
    st.floats(0.01, 5.0),
    st.lists(st.floats(0.0, 1.0), min_size=3, max_size=3),
)
def test_inhibitor_at_its_typical_level_cancels_the_context(levels, active, a_max, present):
    """Property: v_x times the inhibitor's typical history level is exactly A_max, so with
    every kept node at most at its demonstration maximum, an inhibitor at its typical level
    brings A_c to 0; and the weights never depend on the node order."""
    n_h = 40
    history = np.zeros((n_h, 3))
    for j, level in enumerate(levels):
        history[:active, j] = level * (1 + 0.1 * np.arange(active) / active)
    demo = np.zeros((60, 3))
    summary_h, summary_l = _summary(history), _summary(demo)
    v = inhibitor_weights(["a", "b", "c"], summary_h, summary_l, np.array([True, True, False]), a_max)
    assert set(v) == {"a", "b"}
    for j, node in enumerate(["a", "b"]):
        typical = history[:active, j].mean()
        assert v[node] * typical == pytest.approx(a_max)
        positive = a_max * present[j]  # at most A_max
        assert max(0.0, positive - v[node] * typical) == pytest.approx(0.0, abs=1e-9)
    flipped = inhibitor_weights(
        ["c", "b", "a"], _summary(history[:, ::-1]), _summary(demo), np.array([False, True, True]), a_max
    )
    assert flipped == pytest.approx(v)


@settings(max_examples=40, deadline=None)
@given(
    st.lists(st.floats(0.1, 1.0), min_size=40, max_size=40),
    st.lists(st.floats(0.1, 1.0), min_size=60, max_size=60),
    st.integers(15, 40),
)
def test_the_demonstrated_peak_scores_one_and_an_inhibitor_pushes_it_under(person, cups, person_samples):
    """Property, through ContextLearner: whatever the levels, the sample holding every kept
    node at its demonstration maximum scores exactly A_max (ratio 1), and adding a learned
    inhibitor at its typical history level brings the ratio under the threshold."""
    ontology = load_ontology(KITCHEN)
    history = [{"person1": p} if k < person_samples else {} for k, p in enumerate(person)]
    demo = [{"cup1": c, "cup2": c / 2} for c in cups]
    learner = ContextLearner(ontology, test="welch").fit(history, demo)
    context = learner.contexts_["context"]
    peak = {r.node: r.max_l for r in context.rows if r.kept and r.weight > 0}
    assert learner.ratio(peak)["context"] == pytest.approx(1.0)
    assert set(context.inhibitors or {}) == {"person1"}  # (t >= 4.8 at the least: always significant)
    typical = sum(person[:person_samples]) / person_samples
    assert learner.ratio({**peak, "person1": typical})["context"] < context.threshold


# ------------------------------------------------------------------ inhibits links in the ontology


def _inhibit_ontology(extra_links: list[object], version: int = 2) -> dict[str, object]:
    return {
        "semnet": version,
        "name": "t",
        "nodes": {"x": {}, "y": {}, "z": {}},
        "links": [["x", "y", "related-to"], *extra_links],
        "tags": {"TX": ["x"], "TZ": ["z"]},
    }


def _step(ontology, nodes: list[str]) -> dict[str, float]:
    engine = ActivationEngine(ontology, ontology.params())
    positions = np.array(sorted(ontology.index[n] for n in nodes), dtype=np.int64)
    state = engine.step(positions, np.ones(len(positions)))
    return {ontology.node_ids[i]: float(v) for i, v in zip(state.index, state.values)}


def test_inhibits_subtracts_the_inhibitors_spread_by_hand():
    """x -- y (share 1: the inhibits link is no passing link, so W_x is unchanged) gives
    y = 1; z inhibits y with weight 0.4: y = 1 - 0.4 * 1 = 0.6; z keeps its own 1."""
    ontology = ontology_from_dict(_inhibit_ontology([{"a": "z", "b": "y", "type": "inhibits", "weight": 0.4}]))
    assert _step(ontology, ["x"]) == {"x": 1.0, "y": 1.0}
    assert _step(ontology, ["x", "z"]) == pytest.approx({"x": 1.0, "y": 0.6, "z": 1.0})
    assert ontology.graph.max_share.tolist() == [1.0, 1.0, 0.0]


def test_an_inhibition_cycle_is_one_simultaneous_pass_bounded_by_the_spread():
    """y and z inhibit each other: each loses w times the other's positive spread (never an
    inhibited value): y = 1 - 0.5 * 1, z = 1 - 1 * 1 = 0 (dropped); nothing below 0."""
    links = [{"a": "z", "b": "y", "type": "inhibits", "weight": 0.5}, ["y", "z", "inhibits"]]
    ontology = ontology_from_dict(_inhibit_ontology(links))
    assert _step(ontology, ["x", "z"]) == pytest.approx({"x": 1.0, "y": 0.5})


@settings(max_examples=60, deadline=None)
@given(
    st.lists(st.floats(0.001, 3.0), min_size=4, max_size=4),
    st.lists(st.tuples(st.integers(0, 3), st.integers(0, 3), st.floats(0.01, 5.0)), max_size=8),
)
def test_inhibition_stays_between_zero_and_the_spread(values, links):
    """Property: whatever the inhibits links (cycles included), every value after the pass
    lies in [min_activation, its positive spread], and a node no link targets is unchanged."""
    from semnet_cli.core.ontology import InhibitoryLinks

    links = [(a, b, w) for a, b, w in links if a != b]
    spread = SparseActivation(np.arange(4, dtype=np.int64), np.array(values))
    arrays = InhibitoryLinks(
        np.array([a for a, _, _ in links], dtype=np.int64),
        np.array([b for _, b, _ in links], dtype=np.int64),
        np.array([w for _, _, w in links], dtype=np.float64),
    )
    out = inhibit(spread, arrays, 0.001)
    after = dict(zip(out.index.tolist(), out.values.tolist()))
    targets = {b for _, b, _ in links}
    for node, before in enumerate(values):
        if node in after:
            assert 0.001 <= after[node] <= before
        if node not in targets:
            assert after.get(node) == before


def test_ontology_inhibits_links_are_validated(tmp_path: Path, semnet):
    def check(links, version=2):
        path = tmp_path / "o.yaml"
        path.write_text(dump_yaml(_inhibit_ontology(links, version)))
        return semnet("validate", path)

    assert check([["z", "y", "inhibits"], ["y", "z", "inhibits"]]).returncode == 0  # a cycle loads
    one_line_error(check([["x", "y", "inhibits"]]), ":", "joins a pair a positive link joins")
    one_line_error(check([["y", "x", "inhibits"]]), "joins a pair a positive link joins")
    one_line_error(check([["z", "y", "inhibits"]], version=1), "needs 'semnet: 2'")
    one_line_error(check([{"a": "z", "b": "y", "type": "inhibits", "directed": False}]), "cannot be 'directed: false'")
    one_line_error(check([["z", "y", "inhibits"], ["z", "y", "inhibits"]]), "duplicate link")


def test_an_ontology_without_inhibits_links_keeps_format_1_and_its_digest():
    ontology = load_ontology("ontologies/apartment.yaml")
    assert ontology.to_dict()["semnet"] == 1 and not ontology.has_inhibitory_links
    with_inhibits = ontology_from_dict(_inhibit_ontology([["z", "y", "inhibits"]]))
    assert with_inhibits.to_dict()["semnet"] == 2
    assert with_inhibits.to_dict()["links"][1] == {
        "a": "z",
        "b": "y",
        "type": "inhibits",
        "weight": 1.0,
        "directed": True,
    }


# ------------------------------------------------------------------ network files, format 1 and 2


def test_a_format_1_network_from_an_earlier_semnet_loads_and_is_written_back_byte_for_byte(tmp_path: Path):
    network = load_network(FIXTURE_V1)
    assert all(c.inhibitors is None for c in network.contexts.values())
    assert network.format_version == 1
    assert dump_yaml(network.to_dict()) == FIXTURE_V1.read_text()
    recognizer = network.recognizer()
    a = np.zeros(network.ontology.size)
    for node in ("box1", "box", "blue", "color"):
        a[network.ontology.index[node]] = 1.0
    a[network.ontology.index["movable_object"]] = 0.5
    (state,) = recognizer.evaluate(a)
    # equation 6 with the file's weights: 4 nodes at 1 (weight 0.19638...), movable_object at 0.5 (0.09819...)
    assert state.ratio == pytest.approx((4 * 0.19638242894056848 + 0.5 * 0.09819121447028424) / 0.9509043927648579)


def test_a_format_2_network_round_trips_its_inhibitors(tmp_path: Path):
    ontology = load_ontology(KITCHEN)
    network = ContextLearner(ontology, test="welch").fit(*_negation_phases()).network_
    path = tmp_path / "net.yaml"
    network.save(path)
    text = path.read_text()
    assert text.startswith("semnet: 2\n") and "inhibitors:\n      person1: 1.25\n" in text
    loaded = load_network(path)
    assert loaded.contexts["context"].inhibitors == {"person1": 1.25}
    assert dump_yaml(loaded.to_dict()) == text


def test_bad_inhibitors_in_a_network_file_are_one_line_errors(tmp_path: Path, semnet):
    ontology = load_ontology(KITCHEN)
    good = tmp_path / "good.yaml"
    ContextLearner(ontology, test="welch").fit(*_negation_phases()).network_.save(good)
    text = good.read_text()
    cases = {
        "both": (text.replace("      person1: 1.25\n", "      cup1: 1.25\n"), "is both a positive link"),
        "v1": (text.replace("semnet: 2\nkind", "semnet: 1\nkind"), "inhibitors need network format 2"),
        "negative": (text.replace("person1: 1.25\n    nodes", "person1: -1\n    nodes"), "must be positive"),
        "unknown": (text.replace("      person1: 1.25\n", "      ghost: 1.25\n"), "unknown or missing node 'ghost'"),
    }
    for name, (bad, fragment) in cases.items():
        assert bad != text, name
        path = tmp_path / f"{name}.yaml"
        path.write_text(bad)
        line = one_line_error(semnet("validate", path), fragment)
        assert f"{path}:" in line


# ------------------------------------------------------------------ quantity


def _steady(ontology, nodes: list[str]) -> SparseActivation:
    engine = ActivationEngine(ontology, ontology.params())
    positions = np.array(sorted(ontology.index[n] for n in nodes), dtype=np.int64)
    return engine.step(positions, np.ones(len(positions)))


def test_counts_enter_the_activation_with_combine_sum_the_issues_example():
    """Trained with one cup as the normal state and three in the demonstration (docs/model.md
    §9): Cup holds the number of cups in view, and the ratio is 17/60 per cup in view,
    whichever cups they are: 3 other cups 0.85, 1 cup 0.2833, 4 cups 1.1333 (reported, not
    clipped: more than was demonstrated)."""
    ontology = load_ontology(KITCHEN)
    history = [_steady(ontology, ["table1", "cup1"])] * 40
    demo = [_steady(ontology, ["table1", "cup1", "cup2", "cup3"])] * 60
    for test in ("paper", "welch"):
        learner = ContextLearner(ontology, test=test).fit(history, demo)
        context = learner.contexts_["context"]
        expected = {"cup": 0.35, **{f"cup{i}": 0.15 for i in (1, 2, 3)}, **{f"cup{i}": 0.05 for i in (4, 5, 6, 7)}}
        assert context.weights == pytest.approx(expected)
        assert context.a_max == pytest.approx(12 / 7)
        assert context.inhibitors in (None, {})
        ratio = {
            k: learner.ratio(_steady(ontology, ["table1", *[f"cup{i}" for i in range(4, 4 + k)]]))["context"]
            for k in (1, 2, 3, 4)
        }
        assert ratio == pytest.approx({1: 17 / 60, 2: 34 / 60, 3: 0.85, 4: 17 / 15})
        assert _steady(ontology, ["cup4", "cup5", "cup6"]).to_dense(ontology.size)[ontology.index["cup"]] == 3.0
        (count,) = class_counts(ontology, context.rows)
        assert count.describe() == "cup: about 3 instances in the demonstrations, 1 in the history"


def test_with_combine_max_the_class_node_holds_no_count():
    ontology = load_ontology(KITCHEN)
    engine = ActivationEngine(ontology, ontology.params(combine="max"))
    at = np.array(sorted(ontology.index[f"cup{i}"] for i in (1, 2, 3)), dtype=np.int64)
    assert engine.step(at, np.ones(3)).to_dense(ontology.size)[ontology.index["cup"]] == 1.0


# ------------------------------------------------------------------ the CLI end to end, and show


@pytest.fixture(scope="module")
def kitchen(tmp_path_factory) -> dict[str, Path]:
    """The negation example of demos/negation, small: sessions recorded, networks learned."""
    from conftest import run_semnet

    d = tmp_path_factory.mktemp("kitchen")
    logs = {
        "history": write_raw_log(d / "h.mcap", ["T-TABLE1", "T-PERSON1"], seconds=3.9, cmd=None),
        "demo": write_raw_log(d / "d.mcap", ["T-TABLE1", "T-CUP1", "T-CUP2"], seconds=5.9, cmd=None),
        "cups": write_raw_log(d / "c.mcap", ["T-TABLE1", "T-CUP1", "T-CUP2"], seconds=2.0, cmd=None),
        "person": write_raw_log(d / "p.mcap", ["T-TABLE1", "T-CUP1", "T-CUP2", "T-PERSON1"], seconds=2.0, cmd=None),
    }
    run_semnet("record-history", "--ontology", KITCHEN, "--input", logs["history"], "--out", d / "hs.mcap", check=True)
    run_semnet(
        "record-demo", "--ontology", KITCHEN, "--behavior", "clear_table", "--input", logs["demo"],
        "--out", d / "ds.mcap", check=True,
    )  # fmt: skip
    for test in ("paper", "welch"):
        proc = run_semnet(
            "learn", "--ontology", KITCHEN, "--history", d / "hs.mcap", "--demo", d / "ds.mcap", "--test", test,
            "--out", d / f"{test}.yaml", check=True,
        )  # fmt: skip
        (d / f"learn-{test}.txt").write_text(proc.stdout)
    return {**logs, "paper": d / "paper.yaml", "welch": d / "welch.yaml", "folder": d}


def test_cli_cups_with_a_person_trigger_only_under_the_paper_method(kitchen, semnet):
    import json

    def triggered(network: str, log: str) -> tuple[bool, float]:
        proc = semnet("perform", "--network", kitchen[network], "--input", kitchen[log], "--json", check=True)
        result = json.loads(proc.stdout)["contexts"]["clear_table"]
        return result["triggered"], round(result["max_ratio"], 9)  # (A_max is stored to 12 digits)

    assert triggered("paper", "cups") == (True, 1.0)
    assert triggered("paper", "person") == (True, 1.0)
    assert triggered("welch", "cups") == (True, 1.0)
    assert triggered("welch", "person") == (False, 0.0)
    assert kitchen["paper"].read_text().startswith("semnet: 1\n")
    assert kitchen["welch"].read_text().startswith("semnet: 2\n")
    table = (kitchen["folder"] / "learn-welch.txt").read_text()
    assert "-1." in table  # the inhibitors' weights, shown negative in Table 1


def test_cli_learn_inhibitors_off_gives_the_paper_network_for_welch_too(kitchen, semnet, tmp_path):
    d = kitchen["folder"]
    out = tmp_path / "off.yaml"
    semnet(
        "learn", "--ontology", KITCHEN, "--history", d / "hs.mcap", "--demo", d / "ds.mcap", "--test", "welch",
        "--inhibitors", "off", "--out", out, check=True,
    )  # fmt: skip
    assert "inhibitors" not in out.read_text() and out.read_text().startswith("semnet: 1\n")
    proc = semnet(
        "learn", "--ontology", KITCHEN, "--history", d / "hs.mcap", "--demo", d / "ds.mcap",
        "--inhibitors", "maybe", "--out", tmp_path / "x.yaml",
    )  # fmt: skip
    one_line_error(proc, "--inhibitors must be one of auto, on, off")
    assert not (tmp_path / "x.yaml").exists()


def test_show_draws_inhibitors_red_with_a_bar_head(kitchen, tmp_path: Path, semnet):
    from semnet_cli.pipelines.show import build_scene
    from semnet_cli.viz.figure import render_scene

    dot = tmp_path / "n.dot"
    semnet("show", kitchen["welch"], "--out", dot, check=True)
    inhibitor_edges = [ln for ln in dot.read_text().splitlines() if "arrowhead=tee" in ln]
    assert len(inhibitor_edges) == 2 and all('color="#c0392b"' in ln and 'label="-' in ln for ln in inhibitor_edges)
    drawn = render_scene(build_scene(kitchen["welch"]))
    assert drawn.inhibitions == 2
    scene = build_scene(kitchen["welch"], kitchen["person"])  # a person at the table: A_c = 0
    assert scene.contexts[0].activation == 0.0
    assert render_scene(build_scene(kitchen["paper"])).inhibitions == 0


def test_show_draws_inhibits_links_of_the_ontology(tmp_path: Path, semnet):
    path = tmp_path / "o.yaml"
    path.write_text(dump_yaml(_inhibit_ontology([["z", "y", "inhibits"]])))
    dot = tmp_path / "o.dot"
    semnet("show", path, "--out", dot, check=True)
    (edge,) = [ln for ln in dot.read_text().splitlines() if "inhibits" in ln]
    assert "arrowhead=tee" in edge and "#c0392b" in edge
    png = tmp_path / "o.png"
    semnet("show", path, "--out", png, check=True)
    assert png.stat().st_size > 0
    shutil.rmtree(tmp_path)


@pytest.mark.e2e
def test_the_negation_demo_runs_and_its_checks_pass(tmp_path: Path):
    """demos/negation/run.py as `make demo` runs it: exit 0, the numbers of README and
    docs/model.md §9, and a network learned again from its sessions is byte-identical."""
    import json
    import os
    import subprocess
    import sys

    from conftest import HANG_GUARD_S, ROOT, run_semnet

    bindir = Path(sys.executable).parent
    env = {
        **os.environ,
        "OUT": str(tmp_path / "out"),
        "REPORT": str(tmp_path / "report"),
        "SEMNET": str(bindir / "semnet"),
        "PATH": f"{bindir}{os.pathsep}{os.environ.get('PATH', '')}",
    }
    proc = subprocess.run(
        [sys.executable, "demos/negation/run.py"],
        cwd=ROOT,
        env=env,
        capture_output=True,
        text=True,
        timeout=HANG_GUARD_S,
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "FAIL" not in proc.stdout and proc.stdout.count("PASS") == 14
    results = json.loads((tmp_path / "report" / "negation" / "results.json").read_text())
    ratios = {k: {s: (v["max_ratio"], v["triggered"]) for s, v in r.items()} for k, r in results.items()}
    assert ratios["negation, --test paper"] == {
        "cups, nobody at the table": (1.0, True),
        "cups, a person at the table": (1.0, True),
    }
    assert ratios["negation, --test effective"] == {
        "cups, nobody at the table": (1.0, True),
        "cups, a person at the table": (0.0, False),
    }
    for test in ("paper", "effective"):
        assert ratios[f"quantity, --test {test}"] == {
            "three other cups": (0.85, True),
            "one cup": (0.2833, False),
            "four cups": (1.1333, True),
        }
    sessions, again = tmp_path / "out" / "sessions", tmp_path / "again.yaml"
    run_semnet(
        "learn", "--ontology", KITCHEN, "--history", sessions / "neg-history.mcap", "--demo",
        sessions / "neg-demo.mcap", "--test", "effective", "--out", again, check=True,
    )  # fmt: skip
    assert again.read_bytes() == (tmp_path / "out" / "negation-effective.yaml").read_bytes()
    assert (tmp_path / "report" / "negation" / "negation-network.png").stat().st_size > 0
