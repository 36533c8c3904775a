"""The installed ``semnet`` console script as a separate process: version, a usage error,
a bad input and a failed --expect give the exit codes CI scripts rely on (0, 2, 2, 1).
The rest of the suite runs the CLI in-process (conftest.run_semnet), which is faster."""

from __future__ import annotations

from conftest import run_semnet_process

from semnet_cli import __version__


def test_version_prints_and_exits_0() -> None:
    proc = run_semnet_process("--version")
    assert (proc.returncode, proc.stdout) == (0, f"semnet {__version__}\n")


def test_bad_input_is_one_line_on_stderr_with_exit_2(tmp_path) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text("semnet: 1\nnodes: {a: {}}\nlinks:\n  - [a, zz, is-a]\n")
    proc = run_semnet_process("validate", bad)
    assert proc.returncode == 2 and proc.stdout == ""
    assert proc.stderr.count("\n") == 1 and proc.stderr.startswith(f"semnet: error: {bad}:4: ")


def test_unknown_command_is_a_usage_error_with_exit_2() -> None:
    assert run_semnet_process("no-such-command").returncode == 2


def test_a_missed_expect_exits_1(steady_workflow) -> None:
    proc = run_semnet_process(
        "perform", "--network", steady_workflow.network, "--input", steady_workflow.raw_empty,
        "--expect", "moving_object", "--json",
    )  # fmt: skip
    assert proc.returncode == 1 and '"triggered": false' in proc.stdout
    assert proc.stderr.strip() == "semnet: expected context(s) not triggered: moving_object"
