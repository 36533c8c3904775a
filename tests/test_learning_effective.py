"""The learning default, ``--test effective`` (core/moments.py, core/effective.py; docs/model.md
§5b): per-session moments by hand and against numpy, effective sample sizes, the test and
its floors by hand, the verdict that does not drift when every sample is repeated, and the
paper's test untouched."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from semnet_cli.core.activation import SparseActivation
from semnet_cli.core.effective import compare_effective, standardised_difference
from semnet_cli.core.learner import ContextLearner
from semnet_cli.core.moments import SessionMoments, effective_size, lag1_autocorrelation, session_means
from semnet_cli.core.ontology_file import load_ontology
from semnet_cli.core.statistics import LearnSettings, PhaseSummary

ONTOLOGY = "ontologies/apartment.yaml"


def _sparse(values: list[float]) -> list[SparseActivation]:
    """One node (position 0) taking these values, sample after sample."""
    return [
        SparseActivation(np.array([0] if v > 0 else [], dtype=np.int64), np.array([v] if v > 0 else [])) for v in values
    ]


def test_session_moments_by_hand() -> None:
    m = SessionMoments.of(_sparse([1.0, 1.0, 1.0, 0.0, 0.0]), size=2)
    assert m.n == 5 and m.index.tolist() == [0]
    assert (m.s1[0], m.s2[0], m.lag[0], m.first[0], m.last[0]) == (3.0, 3.0, 2.0, 1.0, 0.0)
    # deviations from the mean 0.6: .4 .4 .4 -.6 -.6 -> sum of lag products .44, sum of squares 1.2
    r = lag1_autocorrelation([m], 2)
    assert r[0] == pytest.approx(0.44 / 1.2, abs=1e-12) and r[1] == 0.0
    assert effective_size(5, r, 1)[0] == pytest.approx(5 * (1 - 0.44 / 1.2) / (1 + 0.44 / 1.2), abs=1e-12)


def test_negative_autocorrelation_counts_as_none_and_pairs_never_straddle_sessions() -> None:
    m = SessionMoments.of(_sparse([0.0, 1.0, 1.0, 0.0, 2.0]), size=1)  # lag products sum to -1.24
    assert lag1_autocorrelation([m], 1)[0] == 0.0
    a, b = SessionMoments.of(_sparse([1.0, 1.0]), 1), SessionMoments.of(_sparse([0.0, 0.0]), 1)
    # within each session the node is constant: no variation, no autocorrelation, though the
    # two sessions back to back would show a step
    assert lag1_autocorrelation([a, b], 1)[0] == 0.0
    assert session_means([a, b], 1).tolist() == [[1.0], [0.0]]


@settings(max_examples=60, deadline=None)
@given(
    st.lists(st.lists(st.floats(0.0, 2.0), min_size=3, max_size=3), min_size=1, max_size=40),
    st.integers(1, 7),
)
def test_moments_match_numpy_for_any_batch_size(rows: list[list[float]], batch: int) -> None:
    x = np.array(rows)
    x[x < 0.3] = 0.0  # sparse: many zeros
    samples = [SparseActivation(np.flatnonzero(r), r[np.flatnonzero(r)]) for r in x]
    m = SessionMoments.of(samples, 3, batch=batch)
    dense = {f: m.dense(f, 3) for f in ("s1", "s2", "lag", "first", "last")}
    assert m.n == len(x)
    np.testing.assert_allclose(dense["s1"], x.sum(axis=0), atol=1e-9)
    np.testing.assert_allclose(dense["s2"], (x * x).sum(axis=0), atol=1e-9)
    np.testing.assert_allclose(dense["lag"], (x[:-1] * x[1:]).sum(axis=0), atol=1e-9)
    np.testing.assert_array_equal(dense["first"], x[0])
    np.testing.assert_array_equal(dense["last"], x[-1])
    back = SessionMoments.from_dict(m.to_dict())
    assert back == m


def _phase(n: int, mean: list[float], std: list[float]) -> PhaseSummary:
    mu, sd = np.array(mean), np.array(std)
    active = np.where(mu > 0, n, 0)
    return PhaseSummary(n, mu, sd, active, mu * 2)


def test_effective_test_and_floors_by_hand() -> None:
    # nodes: a small rise (significant at these n, below the effect floor), b a new object,
    # c a fall (significant, direction -1, never kept), e a significant rise of d 0.4
    nodes = ["a", "b", "c", "e"]
    h = _phase(4000, [0.50, 0.0, 0.5, 0.20], [0.3, 0.0, 0.1, 0.2])
    d = _phase(6000, [0.55, 0.8, 0.1, 0.28], [0.3, 0.2, 0.1, 0.2])
    rows = {r.node: r for r in compare_effective(nodes, h, d, LearnSettings())}
    # no session moments: n' = n (the paper's assumption)
    assert rows["a"].n_eff_h == 4000 and rows["a"].n_eff_l == 6000
    # t is History minus Learning, as equation 1 signs it: a rise is negative
    assert rows["a"].t == pytest.approx(-0.05 / np.sqrt(0.09 / 4000 + 0.09 / 6000), rel=1e-9)
    assert rows["a"].effect == pytest.approx(0.05 / 0.3, rel=1e-9)
    assert rows["b"].t == pytest.approx(-0.8 / np.sqrt(0.04 / 6000), rel=1e-9)
    assert rows["c"].t == pytest.approx(0.4 / np.sqrt(0.01 / 4000 + 0.01 / 6000), rel=1e-9)  # a fall: positive
    assert rows["b"].df == pytest.approx(5999, rel=1e-9)  # Welch-Satterthwaite: all of it from the demonstration
    assert rows["b"].effect == pytest.approx(0.8 / np.sqrt(0.02), rel=1e-9)
    assert rows["e"].effect == pytest.approx(0.4, rel=1e-9)
    assert [rows[n].direction for n in nodes] == [1, 1, -1, 1]
    assert [rows[n].kept for n in nodes] == [False, True, False, False]
    assert rows["b"].weight == 1.0 and rows["c"].weight == 0.0
    looser = {r.node: r for r in compare_effective(nodes, h, d, LearnSettings(min_effect=0.1, min_difference=0.0))}
    # weights: each kept node's rise over the sum of the kept rises (0.05 + 0.8 + 0.08)
    assert [looser[n].kept for n in nodes] == [True, True, False, True]
    assert looser["a"].weight == pytest.approx(0.05 / 0.93, rel=1e-9)
    assert looser["e"].weight == pytest.approx(0.08 / 0.93, rel=1e-9)


def test_standardised_difference_of_constant_nodes() -> None:
    h, d = _phase(10, [0.0, 0.5, 0.5], [0.0, 0.0, 0.0]), _phase(10, [1.0, 0.5, 0.2], [0.0, 0.0, 0.0])
    assert standardised_difference(h, d).tolist() == [np.inf, 0.0, -np.inf]


def _series(rng: np.random.Generator, n: int, p_room: float, box_from: int | None) -> list[dict[str, float]]:
    """A 1 Hz-like series: the room in runs of 5 samples (present with probability
    ``p_room``), the blue box from sample ``box_from`` on."""
    out = []
    for k in range(n):
        if k % 5 == 0:
            room = bool(rng.random() < p_room)
        sample = {"living_room": 1.0} if room else {}
        if box_from is not None and k >= box_from:
            sample |= {"box1": 1.0, "blue": 1.0}
        out.append(sample)
    return out


def _fit(test: str, repeat: int) -> dict[str, float]:
    rng = np.random.default_rng(3)
    history = [s for s in _series(rng, 400, 0.5, None) for _ in range(repeat)]
    demo = [s for s in _series(rng, 600, 0.62, 100) for _ in range(repeat)]
    learner = ContextLearner(load_ontology(ONTOLOGY), test=test).fit(history, demo)
    rows = {r.node: r for r in learner.table_["context"]}
    return {"t_room": rows["living_room"].t, "room_kept": rows["living_room"].kept, "box_kept": rows["box1"].kept}


def test_repeating_every_sample_leaves_the_effective_verdict_and_inflates_the_papers() -> None:
    """Ten copies of every sample (10 Hz instead of 1 Hz of the same motion) multiply the
    paper's t by sqrt(10); the effective test's t stays about where it was."""
    paper1, paper10 = _fit("paper", 1), _fit("paper", 10)
    eff1, eff10 = _fit("effective", 1), _fit("effective", 10)
    assert paper10["t_room"] / paper1["t_room"] == pytest.approx(np.sqrt(10), rel=0.02)
    assert 0.7 < eff10["t_room"] / eff1["t_room"] < 1.3
    assert eff1["box_kept"] and eff10["box_kept"] and not eff1["room_kept"] and not eff10["room_kept"]
    assert paper10["room_kept"]  # the drift the default removes


def test_paper_rows_and_files_carry_no_new_columns(tmp_path) -> None:
    learner = ContextLearner(load_ontology(ONTOLOGY), test="paper").fit(
        [{"living_room": 1.0}, {"kitchen": 1.0}] * 5, [{"living_room": 1.0, "box1": 1.0}, {"box1": 0.5}] * 5
    )
    row = learner.table_["context"][0].to_dict()
    assert not {"n_eff_h", "n_eff_l", "effect", "direction"} & set(row)
    learning = learner.network_.to_dict()["contexts"]["context"]["learning"]
    assert learning == {"alpha": 0.05, "test": "paper", "correction": "holm"}


def test_effective_network_file_round_trips(tmp_path) -> None:
    from semnet_cli.core.network_file import load_network

    learner = ContextLearner(load_ontology(ONTOLOGY)).fit(
        [{"living_room": 1.0}, {"kitchen": 1.0}] * 5, [{"living_room": 1.0, "box1": 1.0}, {"box1": 0.5}] * 5
    )
    path = tmp_path / "net.yaml"
    learner.network_.save(path)
    back = load_network(path).contexts["context"]
    assert back.settings == learner.contexts_["context"].settings
    assert back.settings.test == "effective" and back.settings.min_effect == 0.5
    assert [r.to_dict() for r in back.rows] == [r.to_dict() for r in learner.contexts_["context"].rows]
    assert {r.node: r.direction for r in back.rows}["box1"] == 1


def test_cli_defaults_are_the_settings_defaults() -> None:
    from semnet_cli.terminal import options

    assert (LearnSettings.min_effect, LearnSettings.min_difference) == (options.MIN_EFFECT, options.MIN_DIFFERENCE)
    assert LearnSettings().test == "effective" and ContextLearner(load_ontology(ONTOLOGY)).test == "effective"


def test_the_second_world_validates_and_its_tutor_delivers(tmp_path) -> None:
    """demos/workshop (docs/learning.md's second world): its tags are its ontology's and the
    demonstration delivers the crate to the loading bay."""
    from semnet_cli.pipelines.simulate import load_checked_world, simulate

    world = load_checked_world("demos/workshop/world.yaml")
    assert set(world.rooms) == {"office", "corridor", "hall", "loading_bay"}
    result = simulate("demos/workshop/world.yaml", "moving-object", tmp_path / "d.mcap", situation="metal-crate")
    assert result.task_succeeded
    assert load_ontology("ontologies/workshop.yaml").size == 24


def test_learn_prints_why_each_node_is_kept_or_not(steady_workflow, tmp_path) -> None:
    """The default's table: the statistic against its threshold and the effect size per node;
    the paper's: the statistic against its threshold."""
    from conftest import run_semnet

    w = steady_workflow
    args = ["learn", "--ontology", ONTOLOGY, "--history", w.history, "--demo", w.demo, "--replace", "--wide"]
    proc = run_semnet(*args, "--out", tmp_path / "n.yaml", check=True)
    assert "--test effective" in proc.stdout and "n'_H" in proc.stdout
    box = next(line for line in proc.stdout.splitlines() if line.startswith("Box1 "))
    assert "d " in box and ">= 0.5" in box and box.rstrip().endswith("kept")
    sofa = next(line for line in proc.stdout.splitlines() if line.startswith("Sofa1 "))
    assert "not significant" in sofa or "too small a change" in sofa
    paper = run_semnet(*args, "--test", "paper", "--out", tmp_path / "p.yaml", check=True)
    assert "--test paper" in paper.stdout and "n'_H" not in paper.stdout
    assert next(line for line in paper.stdout.splitlines() if line.startswith("Box1 ")).rstrip().endswith("kept")


@settings(max_examples=60, deadline=None)
@given(
    st.lists(
        st.tuples(st.floats(0.0, 1.0), st.floats(0.01, 0.5), st.floats(0.0, 1.0), st.floats(0.01, 0.5)),
        min_size=1,
        max_size=8,
    ),
    st.floats(0.1, 10.0),
)
def test_the_verdict_does_not_depend_on_the_scale_of_activation(nodes, scale) -> None:
    """t, d, the kept nodes and the weights are unchanged when every activation is scaled
    (energy or the combine mode change the scale, not what changed); the mean-rise floor,
    being in activation units, is left out."""
    mh, sh, ml, sl = (np.array(c) for c in zip(*nodes))
    names = [f"n{i}" for i in range(len(nodes))]
    base = LearnSettings(min_difference=0.0)
    a = compare_effective(names, _phase(40, list(mh), list(sh)), _phase(60, list(ml), list(sl)), base)
    b = compare_effective(
        names, _phase(40, list(mh * scale), list(sh * scale)), _phase(60, list(ml * scale), list(sl * scale)), base
    )
    assert [r.kept for r in a] == [r.kept for r in b]
    for x, y in zip(a, b):
        assert y.t == pytest.approx(x.t, rel=1e-9, abs=1e-12)
        assert y.effect == pytest.approx(x.effect, rel=1e-9, abs=1e-12)
        assert y.weight == pytest.approx(x.weight, rel=1e-9, abs=1e-12)


def test_every_test_signs_t_as_equation_1_history_minus_learning() -> None:
    """One sign for t whatever the test: History minus Learning (equation 1), so a node that
    rose has t < 0 under --test paper and the default alike (and +-inf alike for a change of
    a constant node); only the effect size d and the direction are signed by the rise."""
    rng = np.random.default_rng(5)
    history = _series(rng, 400, 0.5, None)
    demo = _series(rng, 600, 0.62, 0)  # the box in every sample: constant in both phases
    ontology = load_ontology(ONTOLOGY)
    tables = {
        test: {r.node: r for r in ContextLearner(ontology, test=test).fit(history, demo).table_["context"]}
        for test in ("paper", "student", "welch", "effective")
    }
    rows = tables["effective"]
    assert rows["box1"].t == -np.inf and tables["paper"]["box1"].t == -np.inf and rows["box1"].direction == 1
    assert rows["living_room"].mu_l > rows["living_room"].mu_h and rows["living_room"].t < 0
    for test, table in tables.items():
        for node, row in table.items():
            if row.tested:
                assert np.sign(row.t) == np.sign(rows[node].t), (test, node, row.t, rows[node].t)
                assert np.sign(row.t) == -np.sign(row.mu_l - row.mu_h), (test, node)
