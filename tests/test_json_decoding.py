"""Message bodies decode exactly as the standard library's json.loads reads them
(io/messages.py goes through orjson where orjson agrees, and through json elsewhere)."""

from __future__ import annotations

import json
import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from semnet_cli.errors import SemnetError
from semnet_cli.io.messages import decode_json, decode_json_message

json_values = st.recursive(
    st.none() | st.booleans() | st.integers() | st.floats(allow_nan=False) | st.text(),
    lambda inner: st.lists(inner, max_size=5) | st.dictionaries(st.text(max_size=5), inner, max_size=5),
    max_leaves=30,
)


def same(a: object, b: object) -> bool:
    """Equal, with the same types throughout (1 is not 1.0) and NaN equal to NaN."""
    if type(a) is not type(b):
        return False
    if isinstance(a, float):
        return (math.isnan(a) and math.isnan(b)) or (a == b and math.copysign(1, a) == math.copysign(1, b))  # type: ignore[arg-type]
    if isinstance(a, list):
        return len(a) == len(b) and all(same(x, y) for x, y in zip(a, b))  # type: ignore[arg-type]
    if isinstance(a, dict):
        return list(a) == list(b) and all(same(a[k], b[k]) for k in a)  # type: ignore[index]
    return a == b


@settings(max_examples=300, deadline=None)
@given(json_values)
def test_decoding_equals_the_standard_library(value: object) -> None:
    data = json.dumps(value).encode()
    assert same(decode_json(data), json.loads(data))


@pytest.mark.parametrize(
    "text",
    [
        b'{"a": NaN, "b": Infinity, "c": -Infinity}',
        b'{"big": 123456789012345678901234567890, "neg": -98765432109876543210}',
        b'{"s": "\\ud800"}',
        b'{"a": 1, "a": 2}',
        b'{"x": 1.7976931348623157e309, "y": 0.12345678901234567890123}',
        '{"t": "ü"}'.encode("utf-16"),
    ],
)
def test_what_orjson_reads_otherwise_goes_to_the_standard_library(text: bytes) -> None:
    assert same(decode_json(text), json.loads(text))


def test_bad_bodies_are_one_line_errors() -> None:
    for data in (b"{", b"[1, 2]", b"\xff\xfe\xfa"):
        with pytest.raises(SemnetError):
            decode_json_message("x.mcap", "/scan", 0, data)
