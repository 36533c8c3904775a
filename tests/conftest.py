"""Shared fixtures: the CLI run in-process (and as a real process for smoke tests), and the
steady-read workflow recorded and learned once per test run through the Python API."""

from __future__ import annotations

import contextlib
import io
import os
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import pytest
from hypothesis import settings

# CI runs the property tests on a fixed sequence of examples (reproducible, never flaky);
# a developer's run draws new ones each time and so keeps finding new edge cases.
settings.register_profile("ci", derandomize=True, deadline=None)
if os.environ.get("CI"):
    settings.load_profile("ci")

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(Path(__file__).resolve().parent))

from rawlogs import BLUE_BOX, RED_BALL, ROOM_AND_SOFA, write_raw_log  # noqa: E402

from semnet_cli.cli import main  # noqa: E402
from semnet_cli.core.ontology_file import load_ontology  # noqa: E402
from semnet_cli.core.statistics import LearnSettings  # noqa: E402
from semnet_cli.pipelines.learn import learn_network  # noqa: E402
from semnet_cli.pipelines.record import record_session  # noqa: E402

ONTOLOGY = ROOT / "ontologies" / "apartment.yaml"

#: How long an end-to-end script may run before the test calls it hung. Its work is bounded by
#: the script itself (fixed seeds, durations and counts); this is a guard against a hang, far
#: above what a loaded machine needs (make demo: a few minutes), and below CI's 90 minutes.
HANG_GUARD_S = 2400


#: Tests of more than a few seconds' work (a simulated run, a learned network, many hypothesis
#: examples): ``make test-fast`` leaves them out, ``make test`` runs them. Measured with
#: ``pytest --durations=0`` (2 s or more on a loaded 2-core machine, or 0.5 s or more idle,
#: summed over a test's parameters, so that the fast tier stays near 20 s). A name here that its
#: module no longer defines is an error, so that the list stays true.
SLOW_TESTS = frozenset(
    {
        "tests/test_activation.py::test_dense_combine_matches_the_dict_and_the_general_path_to_the_bit",
        "tests/test_activation.py::test_engine_is_max_of_spread_and_decayed_previous",
        "tests/test_activation.py::test_even_shares_spread_equals_the_per_edge_spread_to_the_bit",
        "tests/test_activation.py::test_sort_with_order_is_a_stable_argsort",
        "tests/test_activation.py::test_spread_equals_brute_force_path_enumeration",
        "tests/test_activation_reference.py::test_apartment_engine_equals_the_reference_over_a_long_schedule",
        "tests/test_activation_reference.py::test_engine_equals_the_reference_engine",
        "tests/test_activation_reference.py::test_large_decay_merges_equal_the_reference",
        "tests/test_activation_reference.py::test_spread_equals_the_whole_batch_spread",
        "tests/test_bag_corrupt.py::test_inf_and_nan_are_written_as_null_and_read_back_by_every_command",
        "tests/test_bag_kinds.py::test_a_custom_reader_message_is_read_by_its_field_names",
        "tests/test_bag_kinds.py::test_each_bag_kind_learns_the_same_contexts_as_json",
        "tests/test_bag_kinds.py::test_equal_times_in_another_file_order_learn_the_same_network",
        "tests/test_bag_kinds.py::test_session_logs_and_perform_logs_keep_the_foxglove_laser_scan",
        "tests/test_bag_kinds.py::test_the_one_laser_scan_topic_is_the_scan_role_and_it_is_said",
        "tests/test_bag_kinds.py::test_time_header_undoes_transport_latency",
        "tests/test_bag_speed.py::test_beams_rounded_together_are_those_rounded_one_scan_at_a_time",
        "tests/test_bags.py::test_a_shared_value_is_written_as_json_dumps_writes_the_whole",
        "tests/test_bags.py::test_bags_learn_the_same_context_as_json_logs",
        "tests/test_bags.py::test_renamed_topics_with_topic_options_and_perform",
        "tests/test_bags.py::test_rfid_strings_split_on_commas_and_whitespace",
        "tests/test_bags.py::test_simulate_format_ros2_writes_a_standard_bag_deterministically",
        "tests/test_bags.py::test_topic_options_parse",
        "tests/test_bounds.py::test_a_bad_network_number_is_refused_by_validate_and_perform",
        "tests/test_bounds.py::test_a_pipe_is_refused_as_a_log_and_read_once_as_yaml",
        "tests/test_bounds.py::test_absurd_rates_and_durations_are_refused",
        "tests/test_bounds.py::test_samples_are_bounded_by_the_gap_whatever_the_times",
        "tests/test_cli_smoke.py::test_a_missed_expect_exits_1",
        "tests/test_cli_smoke.py::test_bad_input_is_one_line_on_stderr_with_exit_2",
        "tests/test_cli_smoke.py::test_unknown_command_is_a_usage_error_with_exit_2",
        "tests/test_closedloop.py::test_closed_loop_bad_usage_is_one_line_exit_2",
        "tests/test_closedloop.py::test_closed_loop_cli",
        "tests/test_closedloop.py::test_closed_loop_runs_the_robot_and_writes_a_deterministic_log",
        "tests/test_closedloop.py::test_fetch_ball_tutor_delivers_the_ball_to_the_kitchen",
        "tests/test_closedloop.py::test_two_contexts_with_their_own_libraries_and_a_normal_state",
        "tests/test_coding_vectorised.py::test_a_sampler_coding_ahead_gives_the_events_of_one_coding_each_scan",
        "tests/test_coding_vectorised.py::test_a_sampler_keeps_each_reads_strength_as_one_pass_over_the_reads",
        "tests/test_coding_vectorised.py::test_held_masks_leave_out_the_same_beams",
        "tests/test_coding_vectorised.py::test_held_scans_coded_in_blocks_leave_out_the_same_beams",
        "tests/test_coding_vectorised.py::test_odd_beams_within_a_run_are_read_as_the_per_beam_code_reads_them",
        "tests/test_coding_vectorised.py::test_perform_codes_each_block_of_scans_at_once_with_the_same_results",
        "tests/test_coding_vectorised.py::test_scans_coded_in_blocks_equal_the_per_beam_code",
        "tests/test_coding_vectorised.py::test_simulated_logs_give_the_same_events",
        "tests/test_coding_vectorised.py::test_vectorised_laser_coding_equals_the_per_beam_code",
        "tests/test_json_decoding.py::test_decoding_equals_the_standard_library",
        "tests/test_learn_cluster.py::test_a_cluster_learns_the_same_bytes_as_one_process",
        "tests/test_learn_cluster.py::test_a_scheduler_that_does_not_answer_is_a_one_line_error",
        "tests/test_learn_cluster.py::test_an_unreadable_log_fails_the_whole_learn_with_the_log_named",
        "tests/test_learn_cluster.py::test_semnet_starts_without_importing_dask",
        "tests/test_learn_jobs.py::test_learn_with_two_jobs_writes_the_same_bytes_as_one",
        "tests/test_learning_effective.py::test_learn_prints_why_each_node_is_kept_or_not",
        "tests/test_learning_effective.py::test_the_second_world_validates_and_its_tutor_delivers",
        "tests/test_live.py::test_a_malformed_line_is_named_skipped_and_the_rest_kept",
        "tests/test_live.py::test_a_signal_aborts_any_other_command_leaving_nothing",
        "tests/test_live.py::test_a_signal_ends_a_live_recording_with_a_valid_log",
        "tests/test_live.py::test_ctrl_c_during_a_live_perform_keeps_what_was_performed",
        "tests/test_live_ws.py::test_a_server_that_never_answers_is_a_one_line_error",
        "tests/test_live_ws.py::test_the_robot_is_stopped_when_the_drive_ends_or_fails",
        "tests/test_live_ws.py::test_without_drive_nothing_is_published",
        "tests/test_mcap_reader.py::test_reader_gives_the_library_order",
        "tests/test_nearest_known.py::test_a_substitute_that_keeps_the_object_percept_is_the_first_closest_by_its_distance",
        "tests/test_nearest_known.py::test_nearest_known_is_the_first_closest_known_event",
        "tests/test_negation.py::test_cli_cups_with_a_person_trigger_only_under_the_paper_method",
        "tests/test_negation.py::test_show_draws_inhibitors_red_with_a_bar_head",
        "tests/test_negation.py::test_show_draws_inhibits_links_of_the_ontology",
        "tests/test_negation.py::test_the_demonstrated_peak_scores_one_and_an_inhibitor_pushes_it_under",
        "tests/test_outputs.py::test_an_output_is_never_an_input",
        "tests/test_outputs.py::test_an_unwritable_output_is_one_line_and_leaves_nothing",
        "tests/test_outputs.py::test_outputs_respect_the_umask",
        "tests/test_parsers_properties.py::test_ontology_yaml_round_trip",
        "tests/test_parsers_properties.py::test_samples_partition_the_stream",
        "tests/test_percepts.py::test_psl_drives_the_demonstrated_task_in_closed_loop",
        "tests/test_percepts.py::test_sensing_tutor_logs_are_deterministic_and_its_events_are_what_it_saw",
        "tests/test_perform_fast_paths.py::test_emit_gives_out_what_due_gives",
        "tests/test_perform_fast_paths.py::test_perception_gives_the_sources_the_per_sample_code_gave",
        "tests/test_promises_live.py::test_a_line_wrong_in_meaning_costs_only_itself",
        "tests/test_psl.py::test_same_data_and_seed_give_identical_bytes_in_other_processes",
        "tests/test_psl_fuzzy.py::test_fuzzy_gives_crisp_predictions_as_tolerances_go_to_zero",
        "tests/test_show.py::test_cli_show_writes_the_figure",
        "tests/test_show.py::test_dot_of_the_network_links_the_context_to_each_kept_node_with_its_weight",
        "tests/test_show.py::test_pictures_are_byte_identical_across_runs",
        "tests/test_show.py::test_the_demo_figures_are_readable",
        "tests/test_simulate.py::test_every_test_object_is_delivered",
        "tests/test_simulate.py::test_explore_tours_every_room_without_the_box",
        "tests/test_simulate.py::test_moving_object_run_delivers_the_box_and_logs_spec_topics",
        "tests/test_simulate.py::test_no_object_run_follows_the_route_without_grasping",
        "tests/test_simulate.py::test_same_seed_same_bytes_other_seed_other_bytes",
        "tests/test_wordnet.py::test_the_benchmark_without_wordnet_says_how_to_install_it_and_exits_2",
        "tests/test_yaml_fast_path.py::test_fast_path_equals_the_safe_loader",
    }
)


@pytest.hookimpl(tryfirst=True)  # before -m deselects by marker
def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    modules = {}
    for item in items:
        module = item.module if isinstance(item, pytest.Function) else None
        path = item.path.relative_to(ROOT).as_posix()
        modules[path] = module
        name = f"{path}::{getattr(item, 'originalname', item.name)}"
        if name in SLOW_TESTS:
            item.add_marker(pytest.mark.slow)
    for name in SLOW_TESTS:
        path, function = name.split("::")
        if path in modules and not hasattr(modules[path], function):
            raise pytest.UsageError(f"conftest.SLOW_TESTS names {name}, which {path} does not define")


@pytest.fixture(autouse=True)
def _run_from_repo_root(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(ROOT)


def run_semnet(
    *args: object, input: str | bytes | None = None, check: bool = False
) -> subprocess.CompletedProcess[str]:
    """Run the CLI in this process (``semnet_cli.cli.main``, as the console script does),
    with its own stdin (bytes, when given, as a real stdin's ``buffer``), stdout and stderr;
    the result looks like a finished process."""
    argv = [str(a) for a in args]
    out, err = io.StringIO(), io.StringIO()
    stdin = (
        io.TextIOWrapper(io.BytesIO(input), encoding="utf-8") if isinstance(input, bytes) else io.StringIO(input or "")
    )
    saved_stdin = sys.stdin
    sys.stdin = stdin
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            code = main(argv)
    finally:
        sys.stdin = saved_stdin
    proc = subprocess.CompletedProcess(["semnet", *argv], code, out.getvalue(), err.getvalue())
    if check and code != 0:
        raise AssertionError(f"semnet {' '.join(argv)} exited {code}:\n{proc.stderr}")
    return proc


def run_semnet_process(
    *args: object, input: str | None = None, check: bool = False
) -> subprocess.CompletedProcess[str]:
    """Run the real ``semnet`` console script as a separate process, as a user would."""
    exe = Path(sys.executable).parent / "semnet"
    cmd = [str(exe)] if exe.exists() else [sys.executable, "-m", "semnet_cli.cli"]
    proc = subprocess.run(
        [*cmd, *map(str, args)],
        input=input,
        capture_output=True,
        text=True,
        cwd=ROOT,
        env={**os.environ, "COLUMNS": "200"},
    )
    if check and proc.returncode != 0:
        raise AssertionError(f"semnet {' '.join(map(str, args))} exited {proc.returncode}:\n{proc.stderr}")
    return proc


@pytest.fixture
def semnet():  # type: ignore[no-untyped-def]
    return run_semnet


@dataclass(frozen=True)
class SteadyWorkflow:
    """Steady RFID reads (tests/rawlogs.py) recorded and learned once: the history (the living
    room and its sofa, 40 samples at 10 Hz), the blue-box demonstration (60 samples), the
    network learned from them, and raw test runs of the red ball and of the empty room."""

    folder: Path
    raw_history: Path
    raw_demo: Path
    raw_red_ball: Path
    raw_empty: Path
    history: Path
    demo: Path
    network: Path


@pytest.fixture(scope="session")
def steady_workflow(tmp_path_factory: pytest.TempPathFactory) -> SteadyWorkflow:
    d = tmp_path_factory.mktemp("steady")
    write_raw_log(d / "raw_history.mcap", ROOM_AND_SOFA, seconds=3.9)  # 40 samples
    write_raw_log(d / "raw_demo.mcap", [*ROOM_AND_SOFA, BLUE_BOX], seconds=5.9)  # 60 samples
    write_raw_log(d / "raw_redball.mcap", [*ROOM_AND_SOFA, RED_BALL], seconds=2.0)
    write_raw_log(d / "raw_empty.mcap", ROOM_AND_SOFA, seconds=2.0)
    ontology = load_ontology(ONTOLOGY)
    params = ontology.params()
    record_session(ontology, params, [str(d / "raw_history.mcap")], str(d / "history.mcap"), "history")
    record_session(ontology, params, [str(d / "raw_demo.mcap")], str(d / "demo.mcap"), "demonstration", "moving_object")
    learn_network(ONTOLOGY, [str(d / "history.mcap")], [str(d / "demo.mcap")], d / "network.yaml", LearnSettings())
    return SteadyWorkflow(
        d,
        d / "raw_history.mcap",
        d / "raw_demo.mcap",
        d / "raw_redball.mcap",
        d / "raw_empty.mcap",
        d / "history.mcap",
        d / "demo.mcap",
        d / "network.yaml",
    )


def assert_one_line_error(proc: subprocess.CompletedProcess[str], *fragments: str) -> None:
    """A usage or input error as every command must give one: exit 2, one line on stderr
    that starts ``semnet: error:`` and holds each fragment."""
    assert proc.returncode == 2, (proc.returncode, proc.stdout, proc.stderr)
    lines = [ln for ln in proc.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith("semnet: error: "), proc.stderr
    assert "Traceback" not in proc.stderr
    for fragment in fragments:
        assert fragment in lines[0], (fragment, lines[0])
