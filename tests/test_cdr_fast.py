"""io/cdr_fast reads the standard messages as rosbags does: the same values for every
message rosbags writes (either byte order), and rosbags' own error for every payload it
refuses (each prefix of a message, a trailing excess, bad UTF-8)."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from rosbags.serde import SerdeError
from rosbags.typesys import Stores, get_typestore

from semnet_cli.io.cdr_fast import FAST_TYPES, fast_decoder, standard_layout

STORE = get_typestore(Stores.ROS2_HUMBLE)
T = STORE.types

_floats32 = st.floats(width=32, allow_nan=True, allow_infinity=True)
_floats64 = st.floats(allow_nan=False)
_text = st.text(max_size=12)


def _header(sec: int, frame: str) -> Any:
    return T["std_msgs/msg/Header"](stamp=T["builtin_interfaces/msg/Time"](sec=sec, nanosec=7), frame_id=frame)


def _vector(x: float, y: float, z: float) -> Any:
    return T["geometry_msgs/msg/Vector3"](x=x, y=y, z=z)


@st.composite
def messages(draw: st.DrawFn) -> tuple[str, Any]:
    kind = draw(st.sampled_from(sorted(FAST_TYPES)))
    if kind == "std_msgs/msg/String":
        return kind, T[kind](data=draw(_text))
    if kind == "geometry_msgs/msg/Twist":
        v = draw(st.lists(_floats64, min_size=6, max_size=6))
        return kind, T[kind](linear=_vector(*v[:3]), angular=_vector(*v[3:]))
    if kind == "sensor_msgs/msg/LaserScan":
        scalars = draw(st.lists(_floats32, min_size=7, max_size=7))
        ranges = np.array(draw(st.lists(_floats32, max_size=9)), dtype=np.float32)
        intensities = np.array(draw(st.lists(_floats32, max_size=3)), dtype=np.float32)
        names = ["angle_min", "angle_max", "angle_increment", "time_increment", "scan_time", "range_min", "range_max"]
        fields = dict(zip(names, scalars))
        return kind, T[kind](
            header=_header(draw(st.integers(0, 2**31 - 1)), draw(_text)),
            ranges=ranges,
            intensities=intensities,
            **fields,
        )
    v = draw(st.lists(_floats64, min_size=13, max_size=13))
    pose = T["geometry_msgs/msg/Pose"](
        position=T["geometry_msgs/msg/Point"](x=v[0], y=v[1], z=v[2]),
        orientation=T["geometry_msgs/msg/Quaternion"](x=v[3], y=v[4], z=v[5], w=v[6]),
    )
    twist = T["geometry_msgs/msg/Twist"](linear=_vector(*v[7:10]), angular=_vector(*v[10:13]))
    return kind, T[kind](
        header=_header(draw(st.integers(-(2**31), 2**31 - 1)), draw(_text)),
        child_frame_id=draw(_text),
        pose=T["geometry_msgs/msg/PoseWithCovariance"](pose=pose, covariance=np.arange(36, dtype=np.float64)),
        twist=T["geometry_msgs/msg/TwistWithCovariance"](twist=twist, covariance=np.zeros(36)),
    )


def _same(fast: Any, full: Any, path: str = "") -> None:
    """Every attribute the fast reader gives equals rosbags' (arrays bit for bit)."""
    if isinstance(full, np.ndarray):
        assert isinstance(fast, np.ndarray) and fast.tobytes() == full.tobytes() and fast.dtype == full.dtype, path
        return
    if hasattr(fast, "__dict__"):
        for name, value in vars(fast).items():
            _same(value, getattr(full, name), f"{path}.{name}")
        return
    assert type(fast) is type(full) and (fast == full or (fast != fast and full != full)), (path, fast, full)


def _decoders(kind: str) -> tuple[Any, Any]:
    def full(data: bytes) -> Any:
        return STORE.deserialize_cdr(data, kind)

    return fast_decoder(kind, full), full


@settings(max_examples=300, deadline=None)
@given(messages(), st.booleans())
def test_every_message_reads_as_rosbags_reads_it(message: tuple[str, Any], little: bool) -> None:
    kind, msg = message
    data = bytes(STORE.serialize_cdr(msg, kind, little_endian=little))
    fast, full = _decoders(kind)
    _same(fast(data), full(data))


@settings(max_examples=40, deadline=None)
@given(messages())
def test_a_payload_rosbags_refuses_is_refused_with_its_error(message: tuple[str, Any]) -> None:
    kind, msg = message
    data = bytes(STORE.serialize_cdr(msg, kind))
    fast, full = _decoders(kind)
    for bad in [*(data[:n] for n in range(len(data))), data + b"\x00" * 4, data + b"\x00" * 3]:
        try:
            expected: Any = full(bad)
        except SerdeError as exc:
            with pytest.raises(SerdeError) as caught:
                fast(bad)
            assert str(caught.value) == str(exc)
        else:
            _same(fast(bad), expected)


def test_bad_utf8_goes_to_rosbags() -> None:
    data = bytes(STORE.serialize_cdr(T["std_msgs/msg/String"](data="ab"), "std_msgs/msg/String"))
    bad = data.replace(b"ab", b"\xff\xfe")
    fast, full = _decoders("std_msgs/msg/String")
    for decode in (full, fast):
        with pytest.raises(SerdeError, match="Could not deserialize 'std_msgs/msg/String'"):
            decode(bad)


def test_only_the_standard_definitions_are_read_fast() -> None:
    from rosbags.typesys import get_types_from_msg

    standard = STORE.fielddefs
    assert all(standard_layout(standard, standard, kind) for kind in FAST_TYPES)
    assert not standard_layout(standard, standard, "geometry_msgs/msg/TwistStamped")
    other = get_typestore(Stores.EMPTY)
    other.register(get_types_from_msg("float64 data", "std_msgs/msg/String"))  # a bag lying about the type
    assert not standard_layout(other.fielddefs, standard, "std_msgs/msg/String")
    assert standard_layout(get_typestore(Stores.ROS2_JAZZY).fielddefs, standard, "nav_msgs/msg/Odometry")
