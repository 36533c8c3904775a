"""semnet show: DOT text, deterministic SVG/PNG, the context's weights, activation at a time."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest
from rawlogs import T0_NS

from semnet_cli.cli import main
from semnet_cli.core.network_file import load_network
from semnet_cli.core.ontology_file import load_ontology, ontology_from_dict
from semnet_cli.errors import ParameterError, SemnetError
from semnet_cli.io.mcap_log import LogWriter
from semnet_cli.io.messages import NS_PER_S
from semnet_cli.io.topics import ACTIVATION_TOPIC
from semnet_cli.pipelines.perform import perform_log
from semnet_cli.pipelines.show import build_scene, read_activation, render
from semnet_cli.viz.layout import _forest_layout, layout
from semnet_cli.viz.scene import Scene

ONT = "ontologies/apartment.yaml"


@pytest.fixture(scope="module")
def learned(steady_workflow, tmp_path_factory) -> tuple[Path, Path]:
    """The steady-read network (conftest) and a perform log of the red ball."""
    out = tmp_path_factory.mktemp("show") / "P.mcap"
    network = load_network(steady_workflow.network)
    perform_log(network, [str(steady_workflow.raw_red_ball)], str(out))
    return steady_workflow.network, out


def _activation_log(path: Path, samples: list[dict[str, float]], period_s: float = 1.0) -> Path:
    with LogWriter(path) as log:
        for k, values in enumerate(samples):
            log.write(
                ACTIVATION_TOPIC,
                T0_NS + round(k * period_s * NS_PER_S),
                {"sample": k, "nodes": list(values), "values": list(values.values())},
            )
    return path


def test_dot_of_the_ontology_has_every_node_and_typed_link(tmp_path: Path):
    out = tmp_path / "o.dot"
    result = render(ONT, out)
    text = out.read_text()
    o = load_ontology(ONT)
    assert result.nodes == o.size == 23 and result.links == len(o.links) == 19 and result.contexts == 0
    assert text.startswith('graph "apartment" {') and text.rstrip().endswith("}")
    for node in o.node_ids:
        assert re.search(rf'^  "{node}" \[label="{re.escape(o.label(node))}"', text, re.M), node
    assert text.count(" -- ") == 19 and text.count('[label="is-a"]') == 19
    assert '"box1" -- "box" [label="is-a"]' in text


def test_dot_of_the_network_links_the_context_to_each_kept_node_with_its_weight(learned, tmp_path: Path):
    net_path, _ = learned
    out = tmp_path / "n.dot"
    render(net_path, out)
    text = out.read_text()
    ctx = load_network(net_path).contexts["moving_object"]
    assert len(ctx.weights) == 9
    for node, weight in ctx.weights.items():
        assert f'"context:moving_object" -- "{node}" [label="{weight:.4f}"' in text
    assert text.count('"context:moving_object" --') == 9
    assert f"A_max = {ctx.a_max:.4f}" in text


def test_activation_is_read_at_the_nearest_sample_and_eq6_is_shown(learned, tmp_path: Path):
    net_path, perform_log = learned
    scene = build_scene(net_path, perform_log, at_s=1.04)
    assert scene.sample == 10 and scene.at_s == pytest.approx(1.0)
    a = scene.activation
    # steady reads of the red ball's tag (docs/model.md §4)
    assert (
        a["ball1"] == pytest.approx(1.0)
        and a["movable_object"] == pytest.approx(0.5)
        and a["box1"] == pytest.approx(0.125)
    )
    ctx = scene.contexts[0]
    assert ctx.activation == pytest.approx(sum(w * a.get(n, 0.0) for n, w in ctx.weights.items()))
    assert 0.6 < ctx.ratio < 0.62
    out = tmp_path / "p.dot"
    render(net_path, out, perform_log, 1.04)
    text = out.read_text()
    assert '"ball1" [label="Ball1\\n1.000"' in text and f"({ctx.ratio:.0%})" in text


def test_nearest_sample_and_default_peak(tmp_path: Path):
    o = load_ontology(ONT)
    log = _activation_log(tmp_path / "a.mcap", [{"red": 0.1}, {"red": 0.9, "color": 0.9}, {"red": 0.3}, {"red": 0.2}])
    assert read_activation(log, o, [], 2.4)[1:] == (2.0, 2)
    assert read_activation(log, o, [], 2.6)[1:] == (3.0, 3)
    assert read_activation(log, o, [], 3.04)[1:] == (3.0, 3)  # shown as 3.0 s: within the span
    values, t, sample = read_activation(log, o, [], None)  # the peak of the total activation
    assert (t, sample) == (1.0, 1) and values == {"red": 0.9, "color": 0.9}


def test_a_time_after_the_log_s_end_is_an_error_naming_its_span(tmp_path: Path, capsys):
    o = load_ontology(ONT)
    log = _activation_log(tmp_path / "a.mcap", [{"red": 0.1 * k} for k in range(48)])  # 0 to 47 s
    with pytest.raises(
        ParameterError, match=r"^.*a\.mcap: --at 47\.05 s is after the log's end: its samples span 0\.0–47\.0 s$"
    ):
        read_activation(log, o, [], 47.05)
    assert read_activation(log, o, [], 47.0)[1:] == (47.0, 47)
    out = tmp_path / "f.png"
    assert main(["show", ONT, "--activation", str(log), "--at", "500", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err == f"semnet: error: {log}: --at 500 s is after the log's end: its samples span 0.0–47.0 s\n"
    assert not out.exists()


def test_bad_requests_are_one_line_errors_and_leave_no_file(tmp_path: Path):
    o_log = _activation_log(tmp_path / "x.mcap", [{"unicorn": 1.0}])
    with pytest.raises(SemnetError, match="unicorn"):
        render(ONT, tmp_path / "a.svg", o_log, 0.0)
    empty = tmp_path / "empty.mcap"
    with LogWriter(empty) as log:
        log.write("/cmd", 0, {"action": "stop"})
    with pytest.raises(SemnetError, match="no /rfid messages"):  # a raw log: its activation is derived
        render(ONT, tmp_path / "b.dot", empty)
    with pytest.raises(SemnetError, match="--at needs --activation"):
        render(ONT, tmp_path / "c.dot", None, 3.0)
    with pytest.raises(SemnetError, match=r"\.dot, \.svg, \.png"):
        render(ONT, tmp_path / "d.pdf")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["empty.mcap", "x.mcap"]
    assert main(["show", ONT, "--out", str(tmp_path / "e.jpg")]) == 2


def test_forest_layout_puts_classes_above_instances():
    o = load_ontology(ONT)
    pos = _forest_layout(o)
    assert pos is not None
    for link in o.links:  # a is-a b: b is drawn one level above a
        assert pos[link.b][1] == pos[link.a][1] + 1
    xs = sorted(x for x, _ in pos.values())
    assert len(set(pos.values())) == len(pos)  # no two nodes on one spot
    assert pos["chair"][0] == pytest.approx(pos["chair2"][0])  # a parent centred over its children
    assert min(xs) == 0.0


def test_graphs_that_are_not_forests_get_a_seeded_spring_layout():
    data = {
        "semnet": 1,
        "name": "diamond",
        "nodes": {"a": {}, "b": {}, "c": {}, "d": {}},
        "links": [["a", "b", "is-a"], ["a", "c", "is-a"], ["b", "d", "is-a"], ["c", "d", "is-a"]],
        "tags": {},
    }
    o = ontology_from_dict(data)
    assert _forest_layout(o) is None
    first, second = layout(Scene("t", o)), layout(Scene("t", o))
    assert first == second and len(set(first.values())) == 4


def _render_in_fresh_process(args: list[str]) -> None:
    code = f"from semnet_cli.pipelines.show import render; render(*{args!r})"
    subprocess.run([sys.executable, "-c", code], check=True, capture_output=True)


@pytest.mark.parametrize("suffix", [".svg", ".png"])
def test_pictures_are_byte_identical_across_runs(learned, tmp_path: Path, suffix: str):
    net_path, perform_log = learned
    a, b = tmp_path / f"a{suffix}", tmp_path / f"b{suffix}"
    _render_in_fresh_process([str(net_path), str(a), str(perform_log), 1.0])
    _render_in_fresh_process([str(net_path), str(b), str(perform_log), 1.0])
    assert a.read_bytes() == b.read_bytes() and a.stat().st_size > 10_000
    if suffix == ".svg":
        text = a.read_text()
        assert text.startswith("<?xml") and "<text" not in text  # text is drawn as paths: no font needed
    else:
        assert a.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_cli_show_writes_the_figure(learned, tmp_path: Path, capsys):
    net_path, perform_log = learned
    out = tmp_path / "fig.svg"
    assert main(["show", str(net_path), "--activation", str(perform_log), "--at", "1.5", "--out", str(out)]) == 0
    assert out.exists()
    assert "activation at 1.5 s (sample 15)" in capsys.readouterr().err


def test_without_the_plot_extra_show_says_what_to_install(monkeypatch, tmp_path):
    import builtins

    real_import = builtins.__import__

    def no_matplotlib(name, *args, **kwargs):
        if name.split(".")[0] in ("matplotlib", "networkx"):
            raise ImportError(f"No module named {name!r}")
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_matplotlib)
    monkeypatch.delitem(__import__("sys").modules, "matplotlib", raising=False)
    monkeypatch.delitem(__import__("sys").modules, "matplotlib.colors", raising=False)
    with pytest.raises(
        SemnetError, match=r"needs matplotlib, part of the plot extra: pip install -e '\.\[plot\]' in semnet's checkout"
    ):
        render(ONT, tmp_path / "o.png")
    assert not list(tmp_path.iterdir())  # nothing half-written


def test_the_demo_figures_are_readable():
    """Figures 3 and 4 of make demo (its two contexts' weights): no context link through an
    unrelated node, no weight label over a node, a link-type label or another weight label,
    a colour bar up to the largest value drawn, and light text on dark fills."""
    from semnet_cli.viz.figure import render_scene
    from semnet_cli.viz.scene import ContextView
    from semnet_cli.viz.style import fill_color, text_color

    ontology = load_ontology(ONT)
    fetch = {"storage_room": 0.045, "movable_object": 0.086, "box": 0.043, "ball": 0.172, "box1": 0.022}
    fetch |= {"ball1": 0.172, "color": 0.172, "blue": 0.057, "red": 0.172, "green": 0.057}
    moving = {"movable_object": 0.09, "box": 0.18, "ball": 0.045, "box1": 0.18, "ball1": 0.023}
    moving |= {"color": 0.18, "blue": 0.18, "red": 0.06, "green": 0.06}
    contexts = [
        ContextView("fetch_ball", fetch, 0.8066, 0.6, 0.8405),
        ContextView("moving_object", moving, 0.8211, 0.6),
    ]
    for activation in (None, {"place": 2.0, "red": 1.0, "ball1": 1.0}):  # Figure 3, Figure 4
        drawn = render_scene(Scene("t", ontology, contexts, activation=activation))
        assert len(drawn.clearances) == len(fetch) + len(moving)
        assert min(drawn.clearances) > 0  # every link clears every other node and context
        assert drawn.label_overlaps == [0.0] * len(drawn.clearances)
    assert drawn.vmax == 2.0 and drawn.figure.axes[-1].get_ylim() == (0.0, 2.0)  # the colour bar's range
    assert text_color(fill_color(1.04, 1.04)) == "white" and text_color(fill_color(0.3)) == "black"
