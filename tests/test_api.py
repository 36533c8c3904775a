"""The Python API: README's example runs as written, and ContextLearner behaves as a
scikit-learn estimator (parameters kept apart from what is learned, checked in fit)."""

from __future__ import annotations

import contextlib
import io
import re
from pathlib import Path

import numpy as np
import pytest

import semnet_cli
from semnet_cli import ContextLearner, LogMessage, SemnetError, activations, load_ontology
from semnet_cli.errors import FitError

ROOT = Path(__file__).resolve().parent.parent
ONTOLOGY = ROOT / "ontologies" / "apartment.yaml"


def _readme_block(language: str, after: str) -> str:
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    section = text[text.index(after) :]
    match = re.search(rf"```{language}\n(.*?)```", section, re.S)
    assert match is not None
    return match.group(1)


def test_readme_python_example_runs_and_prints_what_readme_says(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(ROOT)
    code = _readme_block("python", "## Use from Python")
    printed = io.StringIO()
    with contextlib.redirect_stdout(printed):
        exec(compile(code, "README.md", "exec"), {"__name__": "readme_example"})
    assert printed.getvalue() == _readme_block("text", "## Use from Python")


def test_public_names_are_importable_and_listed() -> None:
    assert set(semnet_cli.__all__) == {"__version__", *semnet_cli._EXPORTS}
    for name in semnet_cli.__all__:
        assert getattr(semnet_cli, name) is not None
    with pytest.raises(AttributeError):
        semnet_cli.no_such_name  # noqa: B018


def _run(seconds: int, tags: list[str]) -> list[LogMessage]:
    rooms = ["E200-1001", "E200-1003", "E200-1002", "E200-1004"]
    return [LogMessage("/rfid", k * 500_000_000, {"tags": [rooms[(k // 20) % 4], *tags]}) for k in range(2 * seconds)]


@pytest.fixture(scope="module")
def samples() -> tuple[list[semnet_cli.SparseActivation], list[semnet_cli.SparseActivation]]:
    ontology = load_ontology(ONTOLOGY)
    return list(activations(ontology, _run(80, []))), list(activations(ontology, _run(40, ["E200-0001"])))


def test_parameters_are_only_stored_until_fit_checks_them(samples: tuple[list, list]) -> None:
    ontology = load_ontology(ONTOLOGY)
    learner = ContextLearner(ontology, alpha=2.0)
    assert learner.get_params()["alpha"] == 2.0 and not hasattr(learner, "contexts_")
    with pytest.raises(SemnetError, match="alpha must be between 0 and 1"):
        learner.fit(*samples)
    assert learner.set_params(alpha=0.05) is learner
    with pytest.raises(ValueError, match="Invalid parameter 'beta' for estimator ContextLearner"):
        learner.set_params(beta=1)
    learner.fit(samples[0], {"moving_object": samples[1]})
    assert list(learner.contexts_) == ["moving_object"]
    assert len(learner.table_["moving_object"]) == ontology.size
    # 10 Hz (the ontology's default rate) over 0 .. 79.5 s and 0 .. 39.5 s
    assert learner.history_.n == 796 and learner.demonstrations_["moving_object"].n == 396


def test_dense_sparse_and_named_samples_learn_the_same_context(samples: tuple[list, list]) -> None:
    ontology = load_ontology(ONTOLOGY)
    history, demo = samples
    ids = ontology.node_ids
    as_dense = [s.to_dense(ontology.size) for s in demo]
    as_named = [{ids[i]: float(v) for i, v in zip(s.index, s.values)} for s in demo]
    reference = ContextLearner(ontology).fit(history, demo).contexts_["context"]
    for variant in (as_dense, as_named):
        context = ContextLearner(ontology).fit(history, variant).contexts_["context"]
        assert context.weights == reference.weights and context.a_max == reference.a_max


def test_ratio_predict_and_score_on_new_samples(samples: tuple[list, list]) -> None:
    ontology = load_ontology(ONTOLOGY)
    learner = ContextLearner(ontology).fit(samples[0], {"moving_object": samples[1]})
    red_ball = list(activations(ontology, _run(20, ["E200-0002"])))
    empty = list(activations(ontology, _run(20, [])))
    # equation 6 by hand: the red ball's steady activation (docs/model.md §4's worked example,
    # mirrored: ball1 = ball = red = color = 1, movable_object = 1/2, box = 1/4, box1 = 1/8,
    # blue = green = 1/3) against the learned weights and A_max
    steady_red = {"ball1": 1, "ball": 1, "red": 1, "color": 1, "movable_object": 0.5, "box": 0.25, "box1": 0.125}
    steady_red |= {"blue": 1 / 3, "green": 1 / 3}
    context = learner.contexts_["moving_object"]
    by_hand = sum(w * steady_red.get(node, 0.0) for node, w in context.weights.items()) / context.a_max
    assert max(learner.ratio(s)["moving_object"] for s in red_ball) == pytest.approx(by_hand, abs=1e-9)
    assert learner.ratio(steady_red)["moving_object"] == pytest.approx(by_hand, abs=1e-12)
    assert by_hand == pytest.approx(0.6105, abs=1e-4)
    assert learner.predict(empty) == [None] * len(empty)
    assert learner.score(empty, None) == 1.0
    steady = red_ball[10:]  # once the red ball's activation has settled
    assert learner.score(steady, "moving_object") == 1.0
    with pytest.raises(ValueError, match="2 expected labels for 186 samples"):
        learner.score(steady, ["moving_object", None])


def test_fit_errors_name_the_phase(samples: tuple[list, list]) -> None:
    ontology = load_ontology(ONTOLOGY)
    with pytest.raises(FitError, match="the history has 1 sample") as caught:
        ContextLearner(ontology).fit(samples[0][:1], samples[1])
    assert caught.value.behavior is None
    with pytest.raises(FitError, match="no node became significantly more active") as caught:
        ContextLearner(ontology).fit(samples[0], {"idle": samples[0]})
    assert caught.value.behavior == "idle"
    with pytest.raises(SemnetError, match="unknown node 'unicorn'"):
        ContextLearner(ontology).fit(samples[0], [{"unicorn": 1.0}, {"box": 1.0}])
    with pytest.raises(SemnetError, match="a dense sample needs 23 values"):
        ContextLearner(ontology).fit(samples[0], [np.ones(3), np.ones(3)])
