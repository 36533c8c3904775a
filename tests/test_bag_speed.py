"""The fast paths of reading a bag (docs/performance.md) give what the slow ones give:
beams rounded per block of scans equal those rounded scan by scan (inf, NaN, negative zero,
subnormals, negatives), and a bag read with its scans prepared in blocks yields the same
messages, the same bytes and the same errors as one read message by message; activation
values rounded through a table are ``round``'s."""

from __future__ import annotations

import math
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from test_bag_corrupt import GOOD_SCAN, RFID, RFID_DEF, SCAN_MSGDEF, _scan
from test_bags import _mcap_with

from semnet_cli.core.activation import SparseActivation
from semnet_cli.errors import LogFormatError
from semnet_cli.io import normalize_block
from semnet_cli.io.bags import open_log
from semnet_cli.io.messages import encode_json
from semnet_cli.io.normalize import Normalizer, f32_list, f32_lists
from semnet_cli.io.normalize_block import BlockNormalizer
from semnet_cli.pipelines.stream import ActivationJson, SampleActivation, activation_message, rounded_values

#: float32 values where rounding or JSON could go wrong
SPECIAL = [
    0.0,
    -0.0,
    np.inf,
    -np.inf,
    np.nan,
    1e-45,  # the smallest subnormal
    -1e-45,
    1.1754942e-38,  # the largest subnormal
    1.17549435e-38,  # the smallest normal
    3.4028235e38,
    -2.5,
    1e-5,
    9.999999e-5,
    10.0,
    9.999999,
    1e7,
    16777217.0,
]

beams = st.lists(
    st.one_of(st.sampled_from(SPECIAL), st.floats(width=32, allow_nan=True, allow_infinity=True)), max_size=40
).map(lambda v: np.array(v, dtype=np.float32))


def _exact(values: list[float | None]) -> list[str]:
    """Values told apart as bytes do: -0.0 from 0.0, None from a number."""
    return [repr(v) for v in values]


@settings(max_examples=300, deadline=None)
@given(st.lists(beams, max_size=8))
def test_beams_rounded_together_are_those_rounded_one_scan_at_a_time(arrays: list[np.ndarray]) -> None:
    together = f32_lists(arrays)
    assert [_exact(x) for x in together] == [_exact(f32_list(a)) for a in arrays]


def test_special_beams_round_as_alone() -> None:
    special = np.array(SPECIAL, dtype=np.float32)
    joined = f32_lists([special[:5], special[5:], special])
    assert [_exact(x) for x in joined] == [_exact(f32_list(a)) for a in (special[:5], special[5:], special)]
    assert joined[0] == [0.0, 0.0, None, None, None]


def _scans_bag(path: Path, scans: list[bytes]) -> Path:
    return _mcap_with(
        path,
        [
            ("/rfid", "cdr", "std_msgs/msg/String", "ros2msg", RFID_DEF, [RFID]),
            ("/scan", "cdr", "sensor_msgs/msg/LaserScan", "ros2msg", SCAN_MSGDEF, scans),
        ],
    )


def _read(path: Path) -> list[tuple[str, int, bytes]]:
    return [(m.topic, m.t_ns, m.data) for m in open_log(path).messages()]


def _slow(monkeypatch: pytest.MonkeyPatch) -> None:
    """Every message read on its own: no block reader, no scans rounded together."""
    monkeypatch.setattr(BlockNormalizer, "_reader", lambda self, binding: None)
    monkeypatch.setattr(Normalizer, "prepare_scans", lambda self, block: {})


@pytest.mark.parametrize("block", [1, 3, 7, 256])
def test_scans_prepared_in_blocks_give_the_messages_of_one_at_a_time(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, block: int
) -> None:
    special = np.array(SPECIAL, dtype=np.float32)
    scans = [GOOD_SCAN, _scan(special), _scan(special[::-1]), _scan(np.array([], dtype=np.float32))]
    path = _scans_bag(tmp_path / "s.mcap", scans)
    monkeypatch.setattr(normalize_block, "BLOCK", block)
    fast = _read(path)
    _slow(monkeypatch)
    slow = _read(path)
    assert fast == slow
    assert sum(topic == "/scan" for topic, _, _ in fast) == 20 and b"null" in fast[4][2]


@pytest.mark.parametrize("block", [3, 256])
def test_a_bad_scan_in_a_block_is_said_where_it_is(tmp_path: Path, monkeypatch: pytest.MonkeyPatch, block: int) -> None:
    path = _scans_bag(tmp_path / "bad.mcap", [GOOD_SCAN, GOOD_SCAN, GOOD_SCAN[:60]])
    monkeypatch.setattr(normalize_block, "BLOCK", block)
    seen: list[list[tuple[str, int, bytes]]] = []
    errors: list[str] = []
    for slow in (False, True):
        if slow:
            _slow(monkeypatch)
        got: list[tuple[str, int, bytes]] = []
        with pytest.raises(LogFormatError) as exc:
            for m in open_log(path).messages():
                got.append((m.topic, m.t_ns, m.data))
        seen.append(got)
        errors.append(str(exc.value))
    assert seen[0] == seen[1] and len(seen[0]) == 7  # three reads, two good scans and their foxglove scans
    assert errors[0] == errors[1] and "/scan" in errors[0]


@settings(max_examples=300, deadline=None)
@given(
    st.lists(
        st.one_of(
            st.sampled_from([0.0, -0.0, math.nan, math.inf, -math.inf, 1e-13, -4e-13, 5e-13, 0.1 + 0.2, 1 / 3]),
            st.floats(allow_nan=True, allow_infinity=True),
        ),
        max_size=30,
    )
)
def test_activation_values_round_as_round_does(values: list[float]) -> None:
    twice = values + values  # the second time from the table
    assert _exact(rounded_values(twice)) == _exact([round(v, 12) for v in twice])
    assert _exact(rounded_values([-0.0, 0.0, -0.0])) == ["-0.0", "0.0", "-0.0"]


_IDS = ["place", "kök", 'a"b', "ball", "\u007f", "x" * 30]


@settings(max_examples=200, deadline=None)
@given(
    st.lists(
        st.tuples(
            st.lists(st.integers(0, len(_IDS) - 1), unique=True, max_size=6).map(sorted),
            st.lists(st.sampled_from([1.0, 0.5, 1 / 3, 1e-13, 5e-324, 0.1 + 0.2, 2.0**-20]), min_size=6, max_size=6),
            st.lists(st.integers(0, len(_IDS) - 1), unique=True, max_size=3).map(sorted),
            st.integers(0, 3),
        ),
        max_size=12,
    )
)
def test_activation_json_is_the_activation_message_encoded(samples: list[Any]) -> None:
    ontology = SimpleNamespace(node_ids=_IDS)
    writer = ActivationJson(ontology)  # type: ignore[arg-type]
    for k, (index, values, sources, run) in enumerate(samples * 2):  # the second time from what it keeps
        activation = SparseActivation(np.array(index, dtype=np.int64), np.array(values[: len(index)]))
        item = SampleActivation(run, None, np.array(sources, dtype=np.int64), activation, np.zeros(0))  # type: ignore[arg-type]
        assert writer.encode(item, k) == encode_json(activation_message(ontology, item, k))  # type: ignore[arg-type]
