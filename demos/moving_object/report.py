"""Write the Moving Object report and check its targets (run by run.sh; exit 1 on a miss).

Reads what run.sh produced in OUT (the network file with its Table-1 columns per node, the
perform summaries of each test situation and of the energy sweep, the simulator summaries)
and writes into REPORT:

- ``table1.md`` / ``table1.csv``: our Table 1 next to the paper's values, node by node;
- ``situations.md`` / ``situations.csv``: each test situation's ratio A_c / A_max and verdict;
- ``energy.csv`` / ``energy.png``: the red ball's ratio (and A_max) against energy 1..6;
- ``summary.json``: every number above, and the targets with pass/fail;
- ``report.md``: all of it on one page, with the figures.

The targets (issue 3): the context keeps exactly the paper's nine nodes and no place or
furniture node; A_max within 0.02 of 0.8214; the red ball triggers (ratio >= 0.6); red
alone, ball alone and no object do not; and the sessions have n_H = 40, n_L = 60 samples.
"""

from __future__ import annotations

import argparse
import csv
import io
import json
import sys
from pathlib import Path
from typing import Any

import yaml

PAPER_A_MAX = 0.8214
PAPER_RED_BALL_A = 0.5246
PAPER_RED_BALL_RATIO = 0.63
A_MAX_TOLERANCE = 0.02
PAPER_KEPT = {"box", "box1", "blue", "movable_object", "green", "ball1", "red", "ball", "color"}
PLACES_AND_FURNITURE = {
    "place",
    "living_room",
    "bed_room",
    "kitchen",
    "storage_room",
    "furniture",
    "sofa",
    "table",
    "chair",
    "sofa1",
    "table1",
    "chair1",
    "chair2",
    "chair3",
}
N_H, N_L = 40, 60

# Table 1 of the paper, in its row order: mu_H, sigma_H, N_H, mu_L, sigma_L, N_L, t, DF, CI, w ("" = removed).
PAPER_TABLE1 = Path(__file__).resolve().parent / "paper_table1.csv"

# Each test situation: the tag its object carries, the nodes that read activates, and
# whether the paper's method should trigger Moving Object there (None: no expectation).
SITUATIONS: list[tuple[str, str, str, bool | None]] = [
    ("blue-box", "E200-0001", "box1 + blue (the demonstrated object)", True),
    ("red-box", "E200-0003", "box + red", None),
    ("blue-ball", "E200-0004", "ball + blue", None),
    ("red-ball", "E200-0002", "ball1 + red (the paper's test)", True),
    ("red-only", "E200-0005", "red", False),
    ("ball-only", "E200-0006", "ball1", False),
    ("no-object", "", "nothing", False),
]
#: the closed-loop runs of run.sh step 3b (situation names)
CLOSED_LOOP_RUNS = ("blue-box", "ball-in-bed-room", "red-ball")


def _fmt(value: Any, digits: int = 3) -> str:
    if value is None or value == "":
        return ""
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        return f"{value:.{digits}f}"
    return str(value)


def _markdown(header: list[str], rows: list[list[Any]]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    lines += ["| " + " | ".join(_fmt(v) for v in row) + " |" for row in rows]
    return "\n".join(lines) + "\n"


def _csv(header: list[str], rows: list[list[Any]]) -> str:
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(header)
    writer.writerows([["" if v is None else v for v in row] for row in rows])
    return buf.getvalue()


def _df(value: Any) -> Any:
    """Degrees of freedom as the paper prints them: a whole number (Welch's may be fractional)."""
    if value is None or value == "":
        return None
    return int(value) if float(value).is_integer() else round(float(value), 1)


def table1(network: dict[str, Any]) -> tuple[list[str], list[list[Any]]]:
    """Our Table 1 (from the network file's per-node columns) beside the paper's, row by row in
    the paper's own order (paper_table1.csv), then any node the paper does not list."""
    ctx = network["contexts"]["moving_object"]
    labels = {n: (a or {}).get("label", n) for n, a in network["ontology"]["nodes"].items()}
    paper = {row["node"]: row for row in csv.DictReader(PAPER_TABLE1.read_text().splitlines())}
    header = [
        "node",
        "mu_H",
        "sigma_H",
        "N_H",
        "mu_L",
        "sigma_L",
        "N_L",
        "t",
        "DF",
        "t_crit",
        "kept",
        "w",
        "paper mu_H",
        "paper sigma_H",
        "paper N_H",
        "paper mu_L",
        "paper sigma_L",
        "paper N_L",
        "paper t",
        "paper DF",
        "paper CI",
        "paper w",
    ]
    order = list(paper) + [n for n in ctx["nodes"] if n not in paper]
    rows = []
    for node in order:
        ours = ctx["nodes"][node]
        p = paper.get(node, {})
        t = ours.get("t") if ours.get("tested", True) else None
        rows.append(
            [
                labels.get(node, node),
                ours["mu_h"],
                ours["sigma_h"],
                ours["N_h"],
                ours["mu_l"],
                ours["sigma_l"],
                ours["N_l"],
                t,
                _df(ours.get("df")),
                ours.get("t_crit"),
                bool(ours["kept"]),
                ours.get("weight") if ours["kept"] else None,
                *(
                    float(p[k])
                    if k in p and p[k] != "" and k not in ("N_h", "N_l", "df")
                    else (int(p[k]) if k in p and p[k] != "" else None)
                    for k in ("mu_h", "sigma_h", "N_h", "mu_l", "sigma_l", "N_l", "t", "df", "ci", "w")
                ),
            ]
        )
    return header, rows


def energy_plot(points: list[tuple[int, float, float, bool]], threshold: float, path: Path) -> None:
    """Red-ball ratio and A_max against energy (deterministic PNG: no dates in metadata)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(6.0, 3.8), dpi=110)
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(1, 1, 1)
    energies = [p[0] for p in points]
    ax.plot(energies, [p[1] for p in points], "o-", color="#b2182b", label="red ball: max A_c / A_max")
    ax.plot(energies, [p[2] for p in points], "s--", color="#2166ac", label="A_max of the learned context")
    ax.axhline(threshold, color="#555555", lw=1, ls=":", label=f"threshold {threshold:g}")
    ax.axhline(
        PAPER_RED_BALL_RATIO, color="#b2182b", lw=0.8, ls="-.", alpha=0.6, label="paper: red ball 63% (energy unstated)"
    )
    for e, ratio, _, trig in points:
        ax.annotate(
            f"{ratio:.0%}",
            (e, ratio),
            textcoords="offset points",
            xytext=(0, -14 if trig else 8),
            ha="center",
            fontsize=8,
        )
    ax.set_xlabel("energy (link levels activation spreads)")
    ax.set_ylabel("value")
    ax.set_xticks(energies)
    ax.set_ylim(0, 1.1)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="lower right")
    ax.set_title("Degree of generalisation: the red ball against energy", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, format="png", metadata={"Software": "semnet demo"})


def _two_behaviours(
    network: dict[str, Any], out: Path
) -> tuple[list[dict[str, Any]], list[dict[str, Any]], dict[str, Any]]:
    """The learned contexts, who was recognised when on each test run, and the closed-loop run."""
    contexts = []
    for name, ctx in sorted(network["contexts"].items()):
        weights = {n: float(w) for n, w in sorted(ctx.get("weights", {}).items(), key=lambda kv: -kv[1]) if w > 0}
        contexts.append(
            {
                "name": name,
                "a_max": float(ctx["a_max"]),
                "weights": weights,
                "hypotheses": (ctx.get("psl") or {}).get("hypotheses"),
            }
        )
    rows = []
    for name, *_ in SITUATIONS:
        segments = json.loads((out / "perform" / f"{name}.json").read_text()).get("recognition", [])
        spans = ", ".join(f"{s['context']} {s['from_s']:.0f}-{s['to_s']:.0f}" for s in segments) or "none"
        rows.append({"situation": name, "segments": segments, "spans": spans})
    closed_loop = [json.loads((out / "perform" / f"closed-loop-{name}.json").read_text()) for name in CLOSED_LOOP_RUNS]
    return contexts, rows, closed_loop


def _without_sessions(network: dict[str, Any]) -> dict[str, Any]:
    """A network file's data without the session file names (they differ by construction)."""
    out = json.loads(json.dumps(network))
    for context in out.get("contexts", {}).values():
        context.pop("sessions", None)
    return out


def ros2_leg(out: Path) -> dict[str, Any] | None:
    """run.sh step 2c: the networks learned from the ROS 2 bags and from the same runs' JSON
    logs, compared context by context and whole."""
    bag_path, json_path = out / "ros2" / "network.yaml", out / "ros2" / "network-json.yaml"
    if not bag_path.exists() or not json_path.exists():
        return None
    from_bags = _without_sessions(yaml.safe_load(bag_path.read_text()))
    from_json = _without_sessions(yaml.safe_load(json_path.read_text()))
    ctx = from_bags["contexts"]["moving_object"]
    return {
        "contexts_equal": {n: {k: v for k, v in c.items() if k != "psl"} for n, c in from_bags["contexts"].items()}
        == {n: {k: v for k, v in c.items() if k != "psl"} for n, c in from_json["contexts"].items()},
        "network_equal": from_bags == from_json,
        "kept": sorted(n for n, row in ctx["nodes"].items() if row["kept"]),
        "a_max": float(ctx["a_max"]),
    }


def default_leg(out: Path) -> dict[str, Any] | None:
    """The same sessions learned with semnet's default test (``--test effective``,
    docs/learning.md) and the test situations performed on it; None when run.sh made none."""
    path = out / "network-default.yaml"
    if not path.exists():
        return None
    ctx = yaml.safe_load(path.read_text())["contexts"]["moving_object"]
    situations = {}
    for name, _, _, _ in SITUATIONS:
        summary = json.loads((out / "perform-default" / f"{name}.json").read_text())["contexts"]["moving_object"]
        situations[name] = {"max_ratio": summary["max_ratio"], "triggered": summary["triggered"]}
    return {
        "test": ctx["learning"]["test"],
        "a_max": float(ctx["a_max"]),
        "kept": sorted(n for n, row in ctx["nodes"].items() if row["kept"]),
        "weights": ctx.get("weights", {}),
        "situations": situations,
    }


def _default_targets(default: dict[str, Any]) -> list[tuple[str, bool, str]]:
    """The default's targets on the demo's sessions (issue 10's, at K = 1 and 1 Hz)."""
    ratio = {name: s["max_ratio"] for name, s in default["situations"].items()}
    return [
        ("default: the paper's nine nodes kept", set(default["kept"]) == PAPER_KEPT, ", ".join(default["kept"])),
        ("default: blue box ratio >= 0.9", ratio["blue-box"] >= 0.9, f"{ratio['blue-box']:.1%}"),
        ("default: the red ball triggers", default["situations"]["red-ball"]["triggered"], f"{ratio['red-ball']:.1%}"),
        ("default: ball alone <= 0.3", ratio["ball-only"] <= 0.3, f"{ratio['ball-only']:.1%}"),
        ("default: no object <= 0.1", ratio["no-object"] <= 0.1, f"{ratio['no-object']:.1%}"),
    ]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, required=True, help="run.sh's folder of intermediate files")
    parser.add_argument("--report", type=Path, required=True, help="folder to write the report into")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--rate", type=float, default=1.0)
    args = parser.parse_args(argv)
    out, report = args.out, args.report
    report.mkdir(parents=True, exist_ok=True)

    network = yaml.safe_load((out / "network.yaml").read_text())
    ctx = network["contexts"]["moving_object"]
    nodes = ctx["nodes"]
    kept = {n for n, row in nodes.items() if row["kept"]}
    a_max = float(ctx["a_max"])
    threshold = float(ctx["threshold"])
    n_h = int(next(iter(nodes.values()))["n_h"])
    n_l = int(next(iter(nodes.values()))["n_l"])

    header, rows = table1(network)
    (report / "table1.md").write_text(
        f"Table 1, Moving Object (ours: seed {args.seed}, {args.rate:g} Hz, n_H = {n_h}, n_L = {n_l}; "
        f"A_max = {a_max:.4f}, paper 0.8214); rows in the paper's order\n\n" + _markdown(header, rows)
    )
    (report / "table1.csv").write_text(_csv(header, rows))

    situations = []
    for name, tag, perceived, expected in SITUATIONS:
        summary = json.loads((out / "perform" / f"{name}.json").read_text())["contexts"]["moving_object"]
        sim = json.loads((out / "raw" / f"test-{name}.json").read_text())
        verdict = "triggers" if summary["triggered"] else "does not trigger"
        ok = None if expected is None else summary["triggered"] == expected
        situations.append(
            {
                "situation": name,
                "tag": tag,
                "perceived": perceived,
                "max_activation": summary["max_activation"],
                "max_ratio": summary["max_ratio"],
                "triggered": summary["triggered"],
                "first_trigger_s": summary["first_trigger_s"],
                "active_fraction": summary["active_fraction"],
                "expected": expected,
                "verdict": verdict,
                "as_expected": ok,
                "task_succeeded": sim["task_succeeded"],
            }
        )
    s_header = [
        "situation",
        "tag",
        "perceived",
        "max A_c",
        "max A_c / A_max",
        "verdict",
        "first trigger (s)",
        "expected",
        "object delivered",
    ]
    s_rows = [
        [
            s["situation"],
            s["tag"],
            s["perceived"],
            s["max_activation"],
            f"{s['max_ratio']:.1%}",
            s["verdict"],
            s["first_trigger_s"],
            {True: "trigger", False: "no trigger", None: "-"}[s["expected"]],
            s["task_succeeded"],
        ]
        for s in situations
    ]
    (report / "situations.md").write_text(
        f"Test situations (seed {args.seed + 1}), A_max = {a_max:.4f}, threshold {threshold:g}\n\n"
        + _markdown(s_header, s_rows)
    )
    (report / "situations.csv").write_text(_csv(s_header, s_rows))

    energy = []
    for e in range(1, 7):
        summary = json.loads((out / "energy" / f"red-ball-e{e}.json").read_text())["contexts"]["moving_object"]
        energy.append((e, float(summary["max_ratio"]), float(summary["a_max"]), bool(summary["triggered"])))
    (report / "energy.csv").write_text(
        _csv(["energy", "red_ball_max_ratio", "a_max", "triggered"], [list(p) for p in energy])
    )
    energy_plot(energy, threshold, report / "energy.png")

    by_name = {s["situation"]: s for s in situations}
    red = by_name["red-ball"]
    targets = [
        ("n_H = 40 and n_L = 60 samples", n_h == N_H and n_l == N_L, f"n_H = {n_h}, n_L = {n_l}"),
        ("the context keeps exactly the paper's nine nodes", kept == PAPER_KEPT, ", ".join(sorted(kept))),
        (
            "no place or furniture node is kept",
            not (kept & PLACES_AND_FURNITURE),
            ", ".join(sorted(kept & PLACES_AND_FURNITURE)) or "none",
        ),
        (
            f"A_max within {A_MAX_TOLERANCE} of {PAPER_A_MAX}",
            abs(a_max - PAPER_A_MAX) <= A_MAX_TOLERANCE,
            f"A_max = {a_max:.4f}",
        ),
        (
            "the red ball triggers Moving Object (ratio >= 0.6)",
            red["triggered"] and red["max_ratio"] >= threshold,
            f"{red['max_ratio']:.1%}",
        ),
        ("red alone does not trigger", not by_name["red-only"]["triggered"], f"{by_name['red-only']['max_ratio']:.1%}"),
        (
            "ball alone does not trigger",
            not by_name["ball-only"]["triggered"],
            f"{by_name['ball-only']['max_ratio']:.1%}",
        ),
        (
            "no object does not trigger",
            not by_name["no-object"]["triggered"],
            f"{by_name['no-object']['max_ratio']:.1%}",
        ),
    ]
    ros2 = ros2_leg(out)
    if ros2 is not None:
        targets.append(
            (
                "the context learned from ROS 2 bags equals the one from the JSON logs",
                ros2["contexts_equal"],
                f"kept {', '.join(ros2['kept'])}; A_max {ros2['a_max']:.4f}; "
                f"whole network equal: {'yes' if ros2['network_equal'] else 'no'}",
            )
        )
    contexts_doc, recognition_rows, closed_loop = _two_behaviours(network, out)
    demo_sim = json.loads((out / "raw" / "demonstration.json").read_text())
    history_sim = json.loads((out / "raw" / "history.json").read_text())

    summary_doc = {
        "seed": args.seed,
        "rate_hz": args.rate,
        "n_h": n_h,
        "n_l": n_l,
        "a_max": a_max,
        "paper_a_max": PAPER_A_MAX,
        "threshold": threshold,
        "kept": sorted(kept),
        "weights": ctx.get("weights", {}),
        "red_ball": {
            "max_activation": red["max_activation"],
            "max_ratio": red["max_ratio"],
            "paper_activation": PAPER_RED_BALL_A,
            "paper_ratio": PAPER_RED_BALL_RATIO,
        },
        "situations": situations,
        "energy": [{"energy": e, "red_ball_max_ratio": r, "a_max": a, "triggered": t} for e, r, a, t in energy],
        "simulation": {"history": history_sim, "demonstration": demo_sim},
        "ros2": ros2,
        "targets": [{"target": name, "passed": bool(ok), "value": value} for name, ok, value in targets],
        "contexts": contexts_doc,
        "recognition": recognition_rows,
        "closed_loop": closed_loop,
    }
    default = default_leg(out)
    default_targets = _default_targets(default) if default is not None else []
    default_rows = [[n, "PASS" if ok else "FAIL", v] for n, ok, v in default_targets]
    if default is not None:
        summary_doc["default"] = default | {
            "targets": [{"target": name, "passed": bool(ok), "value": value} for name, ok, value in default_targets]
        }
    (report / "summary.json").write_text(json.dumps(summary_doc, indent=2, sort_keys=True) + "\n")

    weights_rows = [[n, w] for n, w in sorted(ctx.get("weights", {}).items(), key=lambda kv: -kv[1])]
    page = [
        "# Moving Object: the paper's experiment, reproduced by `make demo`\n",
        f"Seed {args.seed} (test situations: seed {args.seed + 1}); sessions sampled at {args.rate:g} Hz; "
        f"n_H = {n_h}, n_L = {n_l}. History: explore tour, {history_sim['distance_m']:.1f} m driven. "
        f"Demonstration: {demo_sim['distance_m']:.1f} m, "
        f"box delivered: {'yes' if demo_sim['task_succeeded'] else 'no'}.\n",
        "## Targets\n",
        _markdown(["target", "result", "value"], [[n, "PASS" if ok else "FAIL", v] for n, ok, v in targets]),
        "## Headline numbers\n",
        _markdown(
            ["quantity", "ours", "paper"],
            [
                ["A_max", f"{a_max:.4f}", f"{PAPER_A_MAX:.4f}"],
                ["red ball A_c (max over the run)", f"{red['max_activation']:.4f}", f"{PAPER_RED_BALL_A:.4f}"],
                ["red ball A_c / A_max", f"{red['max_ratio']:.1%}", "63%"],
                ["kept nodes", str(len(kept)), "9"],
            ],
        ),
        "## Context weights\n",
        _markdown(["node", "w"], weights_rows),
        "## Test situations\n",
        (report / "situations.md").read_text().split("\n", 2)[2],
        "## Two behaviours: contexts, recognition, closed loop\n",
        _markdown(
            ["context", "A_max", "kept nodes (weight)", "PSL hypotheses"],
            [
                [
                    c["name"],
                    f"{c['a_max']:.4f}",
                    ", ".join(f"{n} {w:.3f}" for n, w in c["weights"].items()),
                    c["hypotheses"],
                ]
                for c in contexts_doc
            ],
        ),
        "Which context the low-level controller recognised when, on each test run "
        "(PSL recognition among the candidates):\n",
        _markdown(
            ["situation", "recognised (context from-to s)"], [[r["situation"], r["spans"]] for r in recognition_rows]
        ),
        f"Closed loop (seed {args.seed + 1}, `semnet perform --sim`; PSL chooses every action; "
        "the network learned from "
        "the sensing tutor's demonstrations, see `run.sh` step 3b; success rates over 20 seeds: `make bench`):\n",
        _markdown(
            [
                "situation",
                "task",
                "result",
                "recognised (context from-to s)",
                "ticks with no context",
                "object ended at",
            ],
            [
                [
                    run["situation"],
                    run["task"],
                    f"succeeded after {run['success_s']:.1f} s"
                    if run["succeeded"]
                    else f"not achieved in {run['duration_s']:.1f} s",
                    ", ".join(
                        f"{seg['context']} {seg['from_s']:.0f}-{seg['to_s']:.0f}" for seg in run.get("recognition", [])
                    )
                    or "none",
                    f"{run['normal_ticks']} of {run['ticks']}",
                    run["object_at"],
                ]
                for run in closed_loop
            ],
        ),
        "## Table 1 next to the paper\n",
        (report / "table1.md").read_text().split("\n", 2)[2],
        "## Energy\n",
        "![red ball against energy](energy.png)\n",
        _markdown(
            ["energy", "red ball ratio", "A_max", "triggered"],
            [[e, f"{r:.1%}", f"{a:.4f}", t] for e, r, a, t in energy],
        ),
        "## Figures\n",
        "Figure 2, the history network (activation at its peak sample):\n\n![history](fig2-history-network.png)\n",
        "Figure 3, the learned network with its weights:\n\n![learned](fig3-learned-network.png)\n",
        "Figure 4, performing on the red ball (activation at the context's peak):\n\n"
        "![performing](fig4-performing-red-ball.png)\n",
    ]
    if default is not None:
        d_rows = [
            [name, f"{s['max_ratio']:.1%}", f"{default['situations'][name]['max_ratio']:.1%}"]
            for name, s in ((s["situation"], s) for s in situations)
        ]
        default_page = [
            "## The default test beside the paper's\n",
            "The same sessions learned with semnet's default, `--test effective` (docs/learning.md): "
            f"A_max {default['a_max']:.4f}, kept {', '.join(default['kept'])}.\n",
            _markdown(["situation", "paper's test: max A_c / A_max", "default: max A_c / A_max"], d_rows),
            _markdown(["target", "result", "value"], default_rows),
        ]
        (report / "default.md").write_text("\n".join(default_page))
        at = page.index("## Two behaviours: contexts, recognition, closed loop\n")
        page[at:at] = default_page
    (report / "report.md").write_text("\n".join(page))

    targets += default_targets
    failed = [name for name, ok, _ in targets if not ok]
    for name, ok, value in targets:
        print(f"  {'PASS' if ok else 'FAIL'}  {name}: {value}", file=sys.stderr)
    print(f"report written to {report}/report.md", file=sys.stderr)
    if failed:
        print(f"demo: {len(failed)} target(s) failed: {'; '.join(failed)}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
