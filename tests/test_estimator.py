"""ContextLearner is a scikit-learn estimator as scikit-learn itself defines one: its own
``clone``, ``check_is_fitted`` and the estimator checks that apply to an estimator fitted
on activation samples rather than on a numeric matrix (docs/model.md §5).

The checks run here: ``check_estimator_cloneable``, ``check_estimator_repr``,
``check_no_attributes_set_in_init``, ``check_get_params_invariance``, ``check_set_params``,
``check_do_not_raise_errors_in_init_or_set_params``, ``check_valid_tag_types``,
``check_estimator_tags_renamed`` and ``check_parameters_default_constructible``. The
others fit or predict on the random numeric X, y scikit-learn makes (our ``fit`` takes a
history and demonstrations of activation samples over an ontology's nodes), or check
scikit-learn's own ``NotFittedError`` class, which semnet cannot raise without depending on
scikit-learn: the not-fitted error is checked below by its bases and message instead."""

from __future__ import annotations

import pickle
import warnings
from pathlib import Path

import pytest
from sklearn.base import clone
from sklearn.exceptions import NotFittedError as SklearnNotFittedError
from sklearn.utils import estimator_checks
from sklearn.utils.validation import check_is_fitted

import semnet_cli
from semnet_cli import PSL, ActivationParams, ContextLearner, LogMessage, NotFittedError, SemnetError, activations
from semnet_cli.core.ontology_file import load_ontology

ROOT = Path(__file__).resolve().parent.parent
ONTOLOGY = load_ontology(ROOT / "ontologies" / "apartment.yaml")
ROOMS = ["E200-1001", "E200-1003", "E200-1002", "E200-1004"]


def _samples(seconds: int, tags: list[str]) -> list[semnet_cli.SparseActivation]:
    run = [LogMessage("/rfid", k * 500_000_000, {"tags": [ROOMS[(k // 20) % 4], *tags]}) for k in range(2 * seconds)]
    return list(activations(ONTOLOGY, run))


HISTORY, DEMO = _samples(40, []), _samples(20, ["E200-0001"])


def learner() -> ContextLearner:
    return ContextLearner(ONTOLOGY, alpha=0.01, test="welch", params=ActivationParams(rate=5.0), inhibitors="off")


def test_get_params_reads_the_constructor_signature() -> None:
    params = learner().get_params(deep=True)
    assert list(params) == sorted(
        ["ontology", "alpha", "test", "correction", "threshold", "min_effect", "min_difference", "params", "inhibitors"]
    )
    assert params["alpha"] == 0.01 and params["test"] == "welch" and params["ontology"] is ONTOLOGY
    assert learner().get_params(deep=False) == params  # no parameter is an estimator itself
    assert not hasattr(ContextLearner, "_PARAMS")


def test_set_params_round_trip_and_unknown_names() -> None:
    est = learner()
    before = est.get_params()
    assert est.set_params(**before) is est and est.get_params() == before
    assert est.set_params(alpha=0.2, test="paper").get_params()["alpha"] == 0.2 and est.test == "paper"
    assert est.set_params() is est
    with pytest.raises(ValueError, match=r"Invalid parameter 'beta' for estimator ContextLearner\(.*Valid parameters"):
        est.set_params(beta=1)
    with pytest.raises(ValueError, match=r"Invalid parameter 'ontology__name' .*'ontology' has no parameters"):
        est.set_params(ontology__name="x")  # the ontology is no estimator: nothing nested to set


def test_sklearn_clone_makes_an_unfitted_copy_with_equal_parameters() -> None:
    fitted = learner().fit(HISTORY, {"moving_object": DEMO})
    copy = clone(fitted)
    assert type(copy) is ContextLearner and copy is not fitted
    params, original = copy.get_params(), fitted.get_params()
    assert params.keys() == original.keys()
    assert params["ontology"].digest == ONTOLOGY.digest and params["params"] == original["params"]
    assert {k: v for k, v in params.items() if k != "ontology"} == {
        k: v for k, v in original.items() if k != "ontology"
    }
    assert not hasattr(copy, "contexts_") and hasattr(fitted, "contexts_")
    # and the clone learns the same context
    assert copy.fit(HISTORY, {"moving_object": DEMO}).contexts_ == fitted.contexts_


def test_repr_shows_the_parameters_that_differ_from_their_defaults() -> None:
    assert repr(ContextLearner(ONTOLOGY)) == (
        f"ContextLearner(ontology=<Ontology 'apartment' from {ONTOLOGY.source}: 23 nodes, 19 links, 15 tags>)"
    )
    assert repr(ContextLearner(ONTOLOGY, alpha=0.01, test="paper", inhibitors=True)) == (
        f"ContextLearner(alpha=0.01, inhibitors=True, ontology={ONTOLOGY!r}, test='paper')"
    )
    assert repr(ContextLearner(ONTOLOGY, alpha=0.05, threshold=0.6)) == repr(ContextLearner(ONTOLOGY))


@pytest.mark.parametrize(
    "call",
    [
        lambda est: est.predict(DEMO[:3]),
        lambda est: est.predict([]),
        lambda est: est.ratio(DEMO[0]),
        lambda est: est.activation(DEMO[0]),
        lambda est: est.evaluate(DEMO[0]),
        lambda est: est.score(DEMO[:3], "moving_object"),
    ],
)
def test_using_an_unfitted_learner_is_a_not_fitted_error(call) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(NotFittedError) as err:
        call(learner())
    assert isinstance(err.value, ValueError) and isinstance(err.value, AttributeError)
    assert isinstance(err.value, SemnetError)
    assert str(err.value) == (
        "This ContextLearner instance is not fitted yet. Call 'fit' with appropriate arguments before using "
        "this estimator."
    )
    assert type(pickle.loads(pickle.dumps(err.value))) is NotFittedError


def test_sklearn_check_is_fitted() -> None:
    est = learner()
    with pytest.raises(SklearnNotFittedError, match="This ContextLearner instance is not fitted yet"):
        check_is_fitted(est)
    est.fit(HISTORY, {"moving_object": DEMO})
    check_is_fitted(est)
    check_is_fitted(est, ["contexts_", "network_", "recognizer_"])
    assert est.predict(DEMO[:2]) == ["moving_object", "moving_object"]


def test_learned_attributes_are_apart_from_parameters() -> None:
    est = learner()
    assert not [name for name in vars(est) if name.endswith("_")]
    est.fit(HISTORY, {"moving_object": DEMO})
    learned = sorted(name for name in vars(est) if name.endswith("_") and not name.startswith("_"))
    assert learned == ["contexts_", "demonstrations_", "history_", "network_", "recognizer_", "table_"]
    assert not set(learned) & set(est.get_params())


APPLICABLE_CHECKS = [
    "check_estimator_cloneable",
    "check_estimator_repr",
    "check_no_attributes_set_in_init",
    "check_get_params_invariance",
    "check_set_params",
    "check_do_not_raise_errors_in_init_or_set_params",
    "check_valid_tag_types",
    "check_estimator_tags_renamed",
    "check_parameters_default_constructible",
]


@pytest.mark.parametrize("name", APPLICABLE_CHECKS)
def test_sklearn_estimator_checks_that_apply(name: str) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # set_params fuzzing warns about parameters checked only in fit
        getattr(estimator_checks, name)("ContextLearner", learner())


def test_sklearn_clone_of_psl() -> None:
    """PSL (lowlevel/psl.py) takes get_params(deep) as scikit-learn calls it, so its clone works."""
    model = PSL(max_length=3, seed=7).fit([["a", "b", "c"], ["a", "b", "d"]])
    copy = clone(model)
    assert type(copy) is PSL and copy.get_params() == model.get_params() == model.get_params(deep=False)
    assert not hasattr(copy, "library_") and hasattr(model, "library_")
