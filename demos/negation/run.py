"""Negation and quantity, end to end through the semnet CLI (issue 12; docs/model.md §9).

1. Negation: clear the table only when nobody sits at it. In the history a person comes
   and goes, sitting at the table for 60 of its 80 s (6 s at a time, then 2 s away:
   successive samples are not independent, and the default test counts them so); in the
   demonstration two cups stand on it and nobody sits there. The paper's method
   (``--test paper``) gives the person weight 0, so cups with a person at the table
   trigger as cups without one do; ``--test effective`` (the default; inhibitors learned,
   ``--inhibitors auto``) learns the person as an inhibitor: cups alone trigger, cups
   with a person do not.
2. Quantity: serve three cups. The history has one cup on the table, the demonstration
   three. With ``combine: sum`` the Cup node counts the cups in view: three other cups
   trigger, one does not, four do (a ratio above 1: more than was demonstrated).

The raw logs are synthetic (steady RFID reads at 10 Hz, written with semnet's LogWriter),
sampled at 1 Hz as in demos/moving_object. Writes OUT (default out/negation) and
REPORT/negation (default report/negation): the numbers as JSON and the learned negation
network drawn (DOT and PNG). Exits 1 when a check fails.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from semnet_cli.io.mcap_log import LogWriter
from semnet_cli.io.messages import NS_PER_S

HERE = Path(__file__).resolve().parent
ONT = HERE / "ontology.yaml"
SEMNET = os.environ.get("SEMNET", "semnet")
OUT = Path(os.environ.get("OUT", "out/negation"))
REPORT = Path(os.environ.get("REPORT", "report")) / "negation"
T0_NS = 1_700_000_000 * NS_PER_S
SCAN_HZ = 10
THRESHOLD = 0.6

TABLE, PERSON = "T-TABLE1", "T-PERSON1"
CUPS = [f"T-CUP{i}" for i in range(1, 8)]


def write_log(path: Path, spans: list[tuple[float, list[str]]]) -> Path:
    """Steady reads at 10 Hz: each span is (seconds, the tags read throughout it), one after another."""
    path.parent.mkdir(parents=True, exist_ok=True)
    with LogWriter(path) as log:
        k = 0
        for seconds, tags in spans:
            for _ in range(round(seconds * SCAN_HZ)):
                log.write("/rfid", T0_NS + k * NS_PER_S // SCAN_HZ, {"tags": list(tags)})
                k += 1
        log.write("/rfid", T0_NS + k * NS_PER_S // SCAN_HZ, {"tags": list(spans[-1][1])})
    return path


def semnet(*args: object) -> str:
    """Run one semnet command; its stdout (a failure stops the demo with semnet's message)."""
    proc = subprocess.run([SEMNET, *map(str, args)], capture_output=True, text=True)
    if proc.returncode != 0:
        sys.exit(f"demos/negation: semnet {' '.join(map(str, args))} failed:\n{proc.stderr}")
    return proc.stdout


def record(kind: str, raw: Path, out: Path, behavior: str | None = None) -> Path:
    extra = ["--behavior", behavior] if behavior else []
    semnet(f"record-{kind}", "--ontology", ONT, "--rate", 1, *extra, "--input", raw, "--out", out)
    return out


def learn(history: Path, demo: Path, out: Path, test: str) -> str:
    return semnet(
        "learn", "--ontology", ONT, "--history", history, "--demo", demo, "--test", test, "--out", out, "--replace"
    )


def perform(network: Path, raw: Path, context: str) -> dict[str, float | bool]:
    result = json.loads(semnet("perform", "--network", network, "--input", raw, "--json"))["contexts"][context]
    return {"max_ratio": round(result["max_ratio"], 4), "triggered": result["triggered"]}


def main() -> int:
    raw, sessions = OUT / "raw", OUT / "sessions"
    for folder in (raw, sessions, REPORT):
        folder.mkdir(parents=True, exist_ok=True)
    two_cups = [TABLE, CUPS[0], CUPS[1]]
    # 1. negation
    neg_history = record(
        "history",
        write_log(raw / "neg-history.mcap", [(6, [TABLE, PERSON]), (2, [TABLE])] * 10),
        sessions / "neg-history.mcap",
    )
    neg_demo = record(
        "demo", write_log(raw / "neg-demo.mcap", [(59, two_cups)]), sessions / "neg-demo.mcap", "clear_table"
    )
    neg_tests = {
        "cups, nobody at the table": write_log(raw / "cups.mcap", [(20, two_cups)]),
        "cups, a person at the table": write_log(raw / "cups-person.mcap", [(20, [*two_cups, PERSON])]),
    }
    # 2. quantity
    q_history = record(
        "history", write_log(raw / "q-history.mcap", [(39, [TABLE, CUPS[0]])]), sessions / "q-history.mcap"
    )
    q_demo = record(
        "demo", write_log(raw / "q-demo.mcap", [(59, [TABLE, *CUPS[:3]])]), sessions / "q-demo.mcap", "serve"
    )
    q_tests = {
        "three other cups": write_log(raw / "three-other.mcap", [(20, [TABLE, *CUPS[3:6]])]),
        "one cup": write_log(raw / "one.mcap", [(20, [TABLE, CUPS[3]])]),
        "four cups": write_log(raw / "four.mcap", [(20, [TABLE, *CUPS[3:7]])]),
    }
    # the semnet runs of one stage are independent: JOBS at a time (default: one per core)
    pool = ThreadPoolExecutor(int(os.environ.get("JOBS", os.cpu_count() or 1)))
    runs = {
        (example, test): pool.submit(learn, history, demo, OUT / f"{example}-{test}.yaml", test)
        for example, history, demo in (("negation", neg_history, neg_demo), ("quantity", q_history, q_demo))
        for test in ("paper", "effective")
    }
    learned = {f"{example}-{test}": run.result() for (example, test), run in runs.items()}
    performed = {
        (f"{example}, --test {test}", name): pool.submit(perform, OUT / f"{example}-{test}.yaml", log, context)
        for example, tests, context in (("negation", neg_tests, "clear_table"), ("quantity", q_tests, "serve"))
        for test in ("paper", "effective")
        for name, log in tests.items()
    }
    results: dict[str, dict[str, dict[str, float | bool]]] = {}
    for (example, name), run in performed.items():
        results.setdefault(example, {})[name] = run.result()
    pool.shutdown()
    for test in ("paper", "effective"):
        (OUT / f"learn-{test}.txt").write_text(learned[f"negation-{test}"] + learned[f"quantity-{test}"])
    semnet("show", OUT / "negation-effective.yaml", "--out", REPORT / "negation-network.dot")
    semnet("show", OUT / "negation-effective.yaml", "--out", REPORT / "negation-network.png")
    (REPORT / "results.json").write_text(json.dumps(results, indent=2, sort_keys=True) + "\n")

    count_line = "cup: about 3 instances in the demonstrations, 1 in the history"
    checks = [
        ("paper: cups trigger", results["negation, --test paper"]["cups, nobody at the table"]["triggered"]),
        (
            "paper: cups with a person also trigger",
            results["negation, --test paper"]["cups, a person at the table"]["triggered"],
        ),
        (
            "inhibitors: cups trigger (ratio 1)",
            results["negation, --test effective"]["cups, nobody at the table"]["max_ratio"] == 1.0,
        ),
        (
            "inhibitors: cups with a person do not",
            not results["negation, --test effective"]["cups, a person at the table"]["triggered"],
        ),
        ("inhibitors: the person is one", "inhibitors:" in (OUT / "negation-effective.yaml").read_text()),
        ("paper: no inhibitors, format 1", (OUT / "negation-paper.yaml").read_text().startswith("semnet: 1\n")),
    ]
    for test in ("paper", "effective"):
        q = results[f"quantity, --test {test}"]
        checks += [
            (f"{test}: three other cups trigger", bool(q["three other cups"]["triggered"])),
            (f"{test}: one cup does not", not q["one cup"]["triggered"]),
            (
                f"{test}: four cups trigger, ratio above 1",
                bool(q["four cups"]["triggered"]) and float(q["four cups"]["max_ratio"]) > 1,
            ),
            (f"{test}: learn reports the count", count_line in learned[f"quantity-{test}"]),
        ]
    for example, rows in results.items():
        print(example)
        for name, value in rows.items():
            verdict = "triggers" if value["triggered"] else "does not trigger"
            print(f"  {name:30s} ratio {value['max_ratio']:.4f}  {verdict}")
    failed = [name for name, ok in checks if not ok]
    for name, ok in checks:
        print(f"{'PASS' if ok else 'FAIL'}  {name}")
    print(f"wrote {REPORT / 'results.json'}, {REPORT / 'negation-network.png'}", file=sys.stderr)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
