"""From a robot's messages to semnet's own (docs/model.md §8): one normaliser per role and type.

semnet's logs hold JSON messages on /rfid, /cmd, /scan and /pose. A bag holds the robot's
messages, decoded by :mod:`semnet_cli.io.bags` from the encoding its channel declares.
This module binds each role of the topic map (:mod:`semnet_cli.io.topic_map`) to one of
the input's topics, checks that semnet can read it (encoding, type, fields), and turns
every message of a bound topic into semnet's JSON object:

``rfid``
    ``std_msgs/msg/String``: one tag, or several separated by commas or whitespace (readers
    publish one message per tag or one per read cycle; perception pools every read within
    one sample period, docs/model.md §4). An empty string is a read cycle that read nothing.
``cmd``
    ``geometry_msgs/msg/Twist`` (or ``TwistStamped``): ``linear.x`` and ``angular.z``.
``scan``
    ``sensor_msgs/msg/LaserScan``. REP 117: ``+inf`` is no return, ``nan`` an invalid
    return, ``-inf`` a return closer than ``range_min``; JSON has no such numbers, so each
    becomes ``null``, which the laser coding (docs/model.md §7) reads as "nothing seen",
    as it reads a non-positive return or one beyond ``range_max``.
``pose``
    ``nav_msgs/msg/Odometry``, ``geometry_msgs/msg/PoseStamped`` or
    ``PoseWithCovarianceStamped``: x, y and the yaw of the orientation as theta.
``gripper``
    ``std_msgs/msg/String`` ("open" / "closed") or ``std_msgs/msg/Bool`` (true = closed).
    semnet's logs carry the gripper state as the ``gripper`` field of /cmd (the latest one
    commanded), so a gripper message becomes a /cmd repeating the latest velocities with
    the new state (and, when the state changes, the action ``grasp`` or ``release``: a
    Twist names no action, and these two cannot be told from velocities), and every later
    /cmd carries that state.

float32 fields (LaserScan's ranges and angles, a custom float32[]) are widened to the
nearest 7-significant-digit decimal: a float32 holds about 7.2 digits, and this gives back
the value a driver wrote (0.999 m stays 0.999, not 0.99900001287), so a network learned
from a bag equals one learned from the same run logged as JSON.

A JSON channel bound to a role without a custom field map is semnet's own message and is
copied unchanged (no decoding). A custom field map (``fields:``) reads any type, CDR or JSON.
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from semnet_cli.errors import LogFormatError, SemnetError
from semnet_cli.io.messages import NS_PER_S, LogMessage
from semnet_cli.io.topic_map import ROLE_TOPICS, ROLES, FieldSpec, RoleMap, TopicMap
from semnet_cli.io.topics import CMD_TOPIC

JSON = "json"
GRIPPER_STATES = ("open", "closed")
GRASP, RELEASE = "grasp", "release"  #: the actions of a gripper closing and opening (docs/model.md §7)

#: The message types each role reads without a field map (docs/model.md §8).
BUILTIN_TYPES: dict[str, tuple[str, ...]] = {
    "rfid": ("std_msgs/msg/String",),
    "cmd": ("geometry_msgs/msg/Twist", "geometry_msgs/msg/TwistStamped"),
    "scan": ("sensor_msgs/msg/LaserScan",),
    "pose": ("nav_msgs/msg/Odometry", "geometry_msgs/msg/PoseStamped", "geometry_msgs/msg/PoseWithCovarianceStamped"),
    "gripper": ("std_msgs/msg/String", "std_msgs/msg/Bool"),
}

#: Roles bound by type when none of their default topics is present (docs/model.md §8):
#: their types say what they are (a String could be anything), and for those the coding
#: needs, several candidates are an error rather than a guess.
BY_TYPE_ROLES = ("cmd", "scan", "pose")
NEEDED_BY_CODING = ("cmd", "scan")

_TAG_SEPARATORS = re.compile(r"[,\s]+")


@dataclass(frozen=True)
class ChannelInfo:
    """One topic of an input: its message type, the encoding its channel declares, and count."""

    topic: str
    msgtype: str
    encoding: str
    count: int


#: Reads the encoded bytes of one topic's message into a Python object (a dict for JSON).
Decoder = Callable[[bytes], Any]


class InputTypes:
    """What the input knows about message types: the decoder of each topic (None when its
    encoding cannot be decoded, with the reason) and each type's fields (for checking a
    field map before reading a message)."""

    def decoder(self, channel: ChannelInfo) -> tuple[Decoder | None, str]:
        raise NotImplementedError

    def field_type(self, msgtype: str, path: tuple[str, ...]) -> tuple[str | None, str]:
        """The base type name at ``path`` in ``msgtype`` (``""`` for a message), or None and why not."""
        raise NotImplementedError

    def fast_decoder(self, channel: ChannelInfo, decode: Decoder) -> Decoder | None:
        """A faster decoder of the channel's messages for a built-in normaliser, which reads
        only the fields those read and gives ``decode`` what it cannot read; None: none."""
        return None


# ----------------------------------------------------------------------------- numbers


def f32(value: float) -> float:
    """A float32 value widened to the nearest 7-significant-digit decimal (module docstring)."""
    if value == 0 or not math.isfinite(value):
        return value
    return round(value, 6 - math.floor(math.log10(abs(value))))


def finite(value: float) -> float | None:
    """A number as semnet's JSON writes it: itself, or None (``null``) for inf and NaN.

    JSON has no such numbers; every reader of semnet's messages takes ``null`` as the
    field being absent (a scan's ``range_max``: no limit; a beam: nothing seen), so a bag
    holding them is written and read back by every command alike (docs/model.md §8).
    """
    return value if math.isfinite(value) else None


def f32_finite(value: float) -> float | None:
    """:func:`f32` of a float32 field, None for inf and NaN (:func:`finite`)."""
    return f32(value) if math.isfinite(value) else None


def f32_array(values: np.ndarray) -> np.ndarray:
    """A float32 array's values as semnet writes them (7 significant digits, :func:`f32`),
    as a float64 array: NaN for inf and NaN (``null``), +0.0 for a zero.

    One pass of whole-array operations (a scan's few hundred beams cost microseconds); zero
    and the non-finite values, whose logarithm is not finite, are fixed up afterwards.
    """
    x = values.astype(np.float64)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        scale = 10.0 ** (6.0 - np.floor(np.log10(np.abs(x))))
        rounded = np.round(x * scale) / scale
    bad = ~np.isfinite(rounded)
    if bad.any():
        rounded[bad] = np.where(x[bad] == 0, 0.0, np.nan)
    return rounded


def f32_list(values: np.ndarray) -> list[float | None]:
    """A float32 array as JSON numbers: 7 significant digits; inf and nan as None (REP 117)."""
    rounded = f32_array(values)
    out: list[float | None] = rounded.tolist()
    for i in np.flatnonzero(np.isnan(rounded)).tolist():
        out[i] = None
    return out


def f32_lists(arrays: Sequence[np.ndarray]) -> list[list[float | None]]:
    """:func:`f32_list` of each float32 array, made by one :func:`f32_list` of them all joined:
    every step is element by element, so the values are the same, and a scan's 181 beams
    no longer pay a dozen numpy calls of their own (most of their cost)."""
    if not arrays:
        return []
    joined = f32_list(np.concatenate(arrays))
    out: list[list[float | None]] = []
    start = 0
    for a in arrays:
        out.append(joined[start : start + a.size])
        start += a.size
    return out


def number_list(values: Any, is_f32: bool) -> list[float | None]:
    """A sequence of numbers as JSON numbers (None for inf/nan); raises TypeError otherwise."""
    if isinstance(values, np.ndarray):
        if values.dtype == np.float32 or is_f32:
            return f32_list(values.astype(np.float32))
        if values.dtype.kind not in "fiu":
            raise TypeError(f"an array of {values.dtype}")
        arr = values.astype(np.float64)
        out: list[float | None] = arr.tolist()
        if not np.isfinite(arr).all():
            out = [v if v is not None and math.isfinite(v) else None for v in out]
        return out
    if isinstance(values, (str, bytes)) or not isinstance(values, Sequence):
        raise TypeError(f"a {type(values).__name__}")
    result: list[float | None] = []
    for v in values:
        if v is None:
            result.append(None)
            continue
        num = _number(v)
        result.append((f32(num) if is_f32 else num) if math.isfinite(num) else None)
    return result


def _number(value: Any) -> float:
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise TypeError(f"a {type(value).__name__}")
    return float(value)


def yaw(q: Any) -> float:
    """The rotation about z of a quaternion (anything with x, y, z, w)."""
    x, y, z, w = float(q.x), float(q.y), float(q.z), float(q.w)
    return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def split_tags(text: str) -> list[str]:
    """The tags of an RFID String: one tag, or several separated by commas or whitespace."""
    return [tag for tag in _TAG_SEPARATORS.split(text) if tag]


def gripper_state(value: Any) -> str:
    """``open`` / ``closed`` from a String (any case) or a Bool (true = closed)."""
    if isinstance(value, (bool, np.bool_)):
        return "closed" if value else "open"
    if isinstance(value, str) and value.strip().lower() in GRIPPER_STATES:
        return value.strip().lower()
    raise ValueError(f"gripper state must be open or closed (or a Bool), got {value!r}")


# ----------------------------------------------------------------------------- built-in types


#: The RSSI curve (docs/model.md §8): an RSSI in dBm is a strength rising linearly from 0
#: at -80 dBm (a read at the edge of a UHF reader's range) to 1 at -30 dBm (a tag at the
#: antenna), clipped to [0, 1] and rounded to 6 decimals.
RSSI_DBM_RANGE = (-80.0, -30.0)


def rssi_strength(dbm: float) -> float:
    """A strength in [0, 1] from an RSSI in dBm (:data:`RSSI_DBM_RANGE`)."""
    lo, hi = RSSI_DBM_RANGE
    return round(min(1.0, max(0.0, (dbm - lo) / (hi - lo))), 6)


def strength_rssi(strength: float) -> float:
    """The RSSI in dBm a strength is written as (the inverse of :func:`rssi_strength`)."""
    lo, hi = RSSI_DBM_RANGE
    return round(lo + (hi - lo) * strength, 4)


def rfid_items(text: str) -> dict[str, Any]:
    """An RFID String's tags, and their strengths when it gives them: items separated by
    commas or whitespace, each ``TAG`` or ``TAG:RSSI`` (RSSI in dBm, :func:`rssi_strength`).
    Either every item has an RSSI or none has (a ValueError otherwise)."""
    items = split_tags(text)
    if not any(":" in item for item in items):
        return {"tags": items}
    tags, strengths = [], []
    for item in items:
        tag, sep, rssi = item.rpartition(":")
        try:
            value = float(rssi) if sep and tag else math.nan
        except ValueError:
            value = math.nan
        if not math.isfinite(value):
            raise ValueError(
                f"RFID item {item!r}: give every item as TAG:RSSI (RSSI in dBm, e.g. E200-0001:-45) or none"
            )
        tags.append(tag)
        strengths.append(rssi_strength(value))
    return {"tags": tags, "strength": strengths}


def _rfid_string(m: Any) -> dict[str, Any]:
    return rfid_items(m.data)


def _twist(t: Any) -> dict[str, Any]:
    return {"linear": finite(float(t.linear.x)), "angular": finite(float(t.angular.z))}


def _scan(m: Any) -> dict[str, Any]:
    return _scan_with(m, f32_list(np.asarray(m.ranges, dtype=np.float32)))


def _scan_with(m: Any, ranges: list[float | None]) -> dict[str, Any]:
    """:func:`_scan` of ``m`` whose beams are ``ranges`` (:func:`f32_list` of ``m.ranges``)."""
    return {
        "ranges": ranges,
        "angle_min": f32_finite(m.angle_min),
        "angle_increment": f32_finite(m.angle_increment),
        "range_max": f32_finite(m.range_max),
    }


def _pose(p: Any) -> dict[str, Any]:
    return {"x": finite(float(p.position.x)), "y": finite(float(p.position.y)), "theta": finite(yaw(p.orientation))}


_BUILTIN: dict[tuple[str, str], Callable[[Any], dict[str, Any]]] = {
    ("rfid", "std_msgs/msg/String"): _rfid_string,
    ("cmd", "geometry_msgs/msg/Twist"): _twist,
    ("cmd", "geometry_msgs/msg/TwistStamped"): lambda m: _twist(m.twist),
    ("scan", "sensor_msgs/msg/LaserScan"): _scan,
    ("pose", "nav_msgs/msg/Odometry"): lambda m: _pose(m.pose.pose),
    ("pose", "geometry_msgs/msg/PoseStamped"): lambda m: _pose(m.pose),
    ("pose", "geometry_msgs/msg/PoseWithCovarianceStamped"): lambda m: _pose(m.pose.pose),
    ("gripper", "std_msgs/msg/String"): lambda m: {"gripper": gripper_state(m.data)},
    ("gripper", "std_msgs/msg/Bool"): lambda m: {"gripper": gripper_state(bool(m.data))},
}


def _json_gripper(m: Any) -> dict[str, Any]:
    for key in ("gripper", "state", "data"):
        if key in m:
            return {"gripper": gripper_state(m[key])}
    raise ValueError('a JSON gripper message needs "gripper", "state" or "data"')


# ----------------------------------------------------------------------------- custom field maps


def _get(message: Any, path: tuple[str, ...]) -> Any:
    value = message
    for part in path:
        if isinstance(value, dict):
            if part not in value:
                raise KeyError(part)
            value = value[part]
        else:
            if part.startswith("_") or not hasattr(value, part):
                raise KeyError(part)
            value = getattr(value, part)
    return value


def _field_value(role: str, name: str, value: Any, spec: FieldSpec, is_f32: bool) -> Any:
    """One of semnet's values from the message field that carries it."""
    if role == "rfid" and name == "tags":
        if isinstance(value, str):
            return split_tags(value)
        if isinstance(value, (list, tuple)) and all(isinstance(t, str) for t in value):
            return [t.strip() for t in value if t.strip()]
        raise TypeError(f"a {type(value).__name__} (tags are a string or a string[])")
    if role == "rfid" and name == "strength":
        values = number_list(value, is_f32)
        if spec.scale is not None:
            lo, hi = spec.scale
            values = [None if v is None else round(min(1.0, max(0.0, (v - lo) / (hi - lo))), 6) for v in values]
        return values
    if role == "scan" and name == "ranges":
        return number_list(value, is_f32)
    if role == "pose" and name == "theta" and all(hasattr(value, a) for a in ("x", "y", "z", "w")):
        return finite(yaw(value))
    if (role == "cmd" and name == "gripper") or (role == "gripper" and name == "state"):
        return gripper_state(value)
    if name in ("action", "room"):
        if not isinstance(value, str):
            raise TypeError(f"a {type(value).__name__} (a string is needed)")
        return value
    num = _number(value)
    return f32_finite(num) if is_f32 else finite(num)


def _custom(role: str, fields: dict[str, tuple[FieldSpec, bool]]) -> Callable[[Any], dict[str, Any]]:
    def normalise(message: Any) -> dict[str, Any]:
        out: dict[str, Any] = {}
        for name, (spec, is_f32) in fields.items():
            try:
                value = _get(message, spec.path)
            except KeyError:
                raise LookupError(f"the message has no field {'.'.join(spec.path)!r} (for {role}.{name})") from None
            try:
                out[name] = _field_value(role, name, value, spec, is_f32)
            except (TypeError, ValueError) as exc:
                raise LookupError(f"field {'.'.join(spec.path)!r} (for {role}.{name}) is {exc}") from None
        if role == "gripper":
            return {"gripper": out["state"]}
        if role == "rfid" and "strength" in out and len(out["strength"]) != len(out["tags"]):
            raise LookupError(f"{len(out['tags'])} tags but {len(out['strength'])} strengths")
        return out

    return normalise


# ----------------------------------------------------------------------------- RFID reader messages

#: The fields a custom RFID reader message is read from without a field map (the first
#: present of each): its tags (a string or a string[]) and, optionally, their RSSI in dBm
#: (a number or a number[], :func:`rssi_strength`).
READER_TAG_FIELDS = ("tags", "ids", "tag_ids", "epcs", "epc", "tag_id", "id")
READER_RSSI_FIELDS = ("rssi", "rssis", "rssi_dbm")


def reader_fields(msgtype: str, types: InputTypes) -> dict[str, tuple[FieldSpec, bool]] | None:
    """The field map of a custom RFID reader message named by its fields
    (:data:`READER_TAG_FIELDS`, :data:`READER_RSSI_FIELDS`), or None when it has no tag field."""
    tag = next((name for name in READER_TAG_FIELDS if types.field_type(msgtype, (name,))[0] == "string"), None)
    if tag is None:
        return None
    fields: dict[str, tuple[FieldSpec, bool]] = {"tags": (FieldSpec((tag,)), False)}
    for name in READER_RSSI_FIELDS:
        base, _ = types.field_type(msgtype, (name,))
        if base not in (None, "", "string", "bool"):
            fields["strength"] = (FieldSpec((name,), RSSI_DBM_RANGE), base == "float32")
            break
    return fields


# ----------------------------------------------------------------------------- binding


@dataclass
class Binding:
    """One role bound to one topic of the input: how its messages are decoded and normalised."""

    role: str
    channel: ChannelInfo
    decode: Decoder | None  #: None: copied unchanged (semnet's own JSON message)
    normalise: Callable[[Any], dict[str, Any]] | None
    how: str  #: what reads it (``semnet JSON``, ``built-in``, ``field map``)
    #: its type is the standard one, read by :mod:`semnet_cli.io.cdr_fast` (also in blocks)
    standard: bool = False

    @property
    def out_topic(self) -> str:
        return ROLE_TOPICS[self.role]

    def to_json(self) -> dict[str, Any]:
        c = self.channel
        return {"topic": c.topic, "type": c.msgtype, "encoding": c.encoding, "read_as": self.how}


@dataclass
class Bindings:
    """The roles bound in one input, the problems found, and the topics left unread."""

    roles: dict[str, Binding] = field(default_factory=dict)
    problems: dict[str, str] = field(default_factory=dict)  #: topic -> why its role cannot read it
    passthrough: list[ChannelInfo] = field(default_factory=list)  #: other JSON topics, copied as they are
    ignored: list[ChannelInfo] = field(default_factory=list)
    by_type: dict[str, tuple[str, str]] = field(default_factory=dict)  #: role -> (topic, type) found by type

    def role_of(self, topic: str) -> str | None:
        for role, binding in self.roles.items():
            if binding.channel.topic == topic:
                return role
        return None

    def to_json(self) -> dict[str, Any]:
        return {role: self.roles[role].to_json() for role in ROLES if role in self.roles}


def _describe(channel: ChannelInfo) -> str:
    return f"{channel.topic} ({channel.msgtype or 'no type'}, encoding {channel.encoding or 'none'})"


def _supported(role: str) -> str:
    return ", ".join((*BUILTIN_TYPES[role], f"semnet JSON {ROLE_TOPICS[role]}" if role != "gripper" else "JSON"))


def _bind_role(spec: RoleMap, channel: ChannelInfo, types: InputTypes) -> Binding:
    """Bind one role to one topic, or raise a SemnetError saying why it cannot be read."""
    role = spec.role
    where = f"{role} is mapped to {_describe(channel)}"
    hint = "map it with --topic ROLE=TOPIC, or map a custom type's fields with --topics MAP.yaml"
    if spec.msgtype is not None and channel.encoding != JSON and spec.msgtype != channel.msgtype:
        raise SemnetError(f"{where}, but the map ({spec.origin}) is for type {spec.msgtype}", spec.path, spec.line)
    decode, why = types.decoder(channel)
    if decode is None:
        raise SemnetError(f"{where}: semnet cannot decode this encoding ({why}); supported: json, cdr, ros1")
    if spec.fields is not None:
        checked: dict[str, tuple[FieldSpec, bool]] = {}
        for name, fspec in spec.fields.items():
            is_f32 = False
            if channel.encoding != JSON:
                base, reason = types.field_type(channel.msgtype, fspec.path)
                if base is None:
                    raise SemnetError(f"{where}: {role}.{name}: {reason}", spec.path, fspec.line or spec.line)
                is_f32 = base == "float32"
            checked[name] = (fspec, is_f32)
        return Binding(role, channel, decode, _custom(role, checked), "field map")
    if channel.encoding == JSON:
        if role == "gripper":
            return Binding(role, channel, decode, _json_gripper, "semnet JSON")
        return Binding(role, channel, None, None, "semnet JSON")
    normalise = _BUILTIN.get((role, channel.msgtype))
    if normalise is None and role == "rfid":
        fields = reader_fields(channel.msgtype, types)
        if fields is not None:
            return Binding(role, channel, decode, _custom(role, fields), "reader fields")
    if normalise is None:
        raise SemnetError(f"{where}: this type is not supported for {role} (supported: {_supported(role)}); {hint}")
    fast = types.fast_decoder(channel, decode)
    return Binding(role, channel, fast or decode, normalise, "built-in", standard=fast is not None)


def _by_type(topic_map: TopicMap, role: str, channels: list[ChannelInfo], source: str) -> ChannelInfo | None:
    """The one topic of the role's built-in types when none of its topics is present and
    the user named none (:data:`BY_TYPE_ROLES`); several are an error for a role the
    coding needs (listing them and the option that chooses), else left unread."""
    spec = topic_map[role]
    if role not in BY_TYPE_ROLES or spec.explicit or not spec.topics:
        return None
    named = {t for r in ROLES for t in topic_map[r].topics}
    found = [
        c
        for c in channels
        if c.msgtype in BUILTIN_TYPES[role] and c.encoding != JSON and c.count > 0 and c.topic not in named
    ]
    if len(found) > 1 and role in NEEDED_BY_CODING:
        listed = ", ".join(f"{c.topic} ({c.msgtype})" for c in found)
        raise SemnetError(
            f"{role}: no {' or '.join(spec.topics)}, and {len(found)} topics of its types: {listed}; "
            f"choose one with --topic {role}={found[0].topic}",
            source,
        )
    return found[0] if len(found) == 1 else None


def bind(topic_map: TopicMap, channels: list[ChannelInfo], types: InputTypes, source: str) -> Bindings:
    """Bind every role of the map to the input's topics (first candidate present wins).

    Raises a one-line SemnetError (naming ``source``, the topic, its type and encoding) for a
    role that names a missing topic, a topic of an unsupported type or encoding, or a field
    that the type does not have; /rfid must be found, as nothing is perceived without it.
    """
    by_topic = {c.topic: c for c in channels}
    out = Bindings()
    bound_topics: set[str] = set()
    for role in ROLES:
        spec = topic_map[role]
        found = next((by_topic[t] for t in spec.topics if t in by_topic), None)
        if role == "rfid" and not spec.explicit and (found is None or found.count == 0):
            listed = ", ".join(sorted(by_topic)) or "none"
            raise SemnetError(f"no /rfid messages in this log (topics: {listed}): nothing to perceive", source)
        if found is None:
            found = _by_type(topic_map, role, channels, source)
            if found is not None:
                out.by_type[role] = (found.topic, found.msgtype)
        if found is None:
            if spec.topics and (spec.explicit or role == "rfid"):
                listed = ", ".join(sorted(by_topic)) or "none"
                what = spec.topics[0] if len(spec.topics) == 1 else " or ".join(spec.topics)
                via = "" if spec.origin == "default" else f" (by {spec.origin})"
                raise SemnetError(
                    f"{role} is mapped to {what}{via}, which this input does not have (topics: {listed})", source
                )
            continue
        if found.topic in bound_topics:
            other = out.role_of(found.topic)
            raise SemnetError(
                f"{role} and {other} are both mapped to {found.topic}: give each role its own topic", source
            )
        try:
            out.roles[role] = _bind_role(spec, found, types)
        except SemnetError as exc:
            raise SemnetError(exc.message, exc.path or source, exc.line) from None
        bound_topics.add(found.topic)
    taken = set(ROLE_TOPICS.values())
    for channel in channels:
        if channel.topic in bound_topics:
            continue
        if channel.encoding == JSON and channel.topic not in taken:
            out.passthrough.append(channel)
        else:
            out.ignored.append(channel)
    return out


def try_bind_roles(topic_map: TopicMap, channels: list[ChannelInfo], types: InputTypes) -> dict[str, str]:
    """For ``semnet inspect``: the role each topic feeds under the map, or why it cannot
    (topic -> ``role`` or ``role: problem``); never raises."""
    by_topic = {c.topic: c for c in channels}
    out: dict[str, str] = {}
    for role in ROLES:
        spec = topic_map[role]
        found = next((by_topic[t] for t in spec.topics if t in by_topic), None)
        if found is None:
            try:
                found = _by_type(topic_map, role, channels, "")
            except SemnetError as exc:
                for c in channels:
                    if c.msgtype in BUILTIN_TYPES[role] and c.topic not in out:
                        out[c.topic] = f"{role}? ({exc.message.split('; ')[-1]})"
                continue
        if found is None:
            continue
        try:
            _bind_role(spec, found, types)
            label = role
        except SemnetError as exc:
            label = f"{role}: cannot read ({exc.message.split(': ', 1)[-1]})"
        out[found.topic] = f"{out[found.topic]}, {label}" if found.topic in out else label
    return out


# ----------------------------------------------------------------------------- the stream


class Normalizer:
    """Turns the bound topics' messages of one input into semnet's messages, in order.

    Keeps the latest gripper state and velocities (module docstring: the gripper state
    travels on /cmd).
    """

    def __init__(self, bindings: Bindings, source: str) -> None:
        self.by_topic = {b.channel.topic: b for b in bindings.roles.values()}
        for channel in bindings.passthrough:
            self.by_topic.setdefault(channel.topic, Binding("", channel, None, None, "copied"))
        self.source = source
        self.merge_gripper = "gripper" in bindings.roles
        self.cmd_binding = bindings.roles.get("cmd")
        #: the velocities a gripper message repeats come from a normaliser (finite numbers only)
        self.cmd_finite = self.cmd_binding is None or self.cmd_binding.normalise is not None
        self.gripper: str | None = None
        self.velocities: dict[str, Any] = {}
        #: the ``header.frame_id`` of the latest scan decoded from a bag (its Foxglove frame)
        self.scan_frame = ""
        scan = bindings.roles.get("scan")
        #: the topic of the scan role, whose messages :meth:`prepare_scans` takes in blocks
        self.scan_topic = scan.channel.topic if scan is not None else None
        #: topic -> semnet topic, for the topics whose messages are copied as they are (their
        #: bytes are semnet's JSON and nothing is merged into them): most messages of a log
        self.copied = {
            topic: (b.out_topic if b.role else topic)
            for topic, b in self.by_topic.items()
            if b.decode is None and not (self.merge_gripper and b.role == "cmd")
        }

    def prepare_scans(self, block: Sequence[tuple[str, int, bytes]]) -> dict[int, tuple[Any, dict[str, Any]]]:
        """The decoded and normalised scans of a block of input messages (built-in LaserScan
        binding), by position in the block, their beams rounded together (:func:`f32_lists`).
        A scan that fails to decode or normalise is left out: :meth:`message` then meets it
        in its turn and says what is wrong, as without this step."""
        scan = self.by_topic.get(self.scan_topic) if self.scan_topic is not None else None
        if scan is None or scan.decode is None or scan.normalise is not _scan:
            return {}
        found: list[tuple[int, Any, np.ndarray]] = []
        for i, (topic, _, data) in enumerate(block):
            if topic == self.scan_topic:
                try:
                    decoded = scan.decode(data)
                    found.append((i, decoded, np.asarray(decoded.ranges, dtype=np.float32)))
                except Exception:  # said by message() when it meets this scan
                    continue
        out: dict[int, tuple[Any, dict[str, Any]]] = {}
        for (i, decoded, _), ranges in zip(found, f32_lists([a for _, _, a in found])):
            try:
                out[i] = (decoded, _scan_with(decoded, ranges))
            except Exception:  # (as above)
                continue
        return out

    def message(
        self, topic: str, t_ns: int, data: bytes, prepared: tuple[Any, dict[str, Any]] | None = None
    ) -> LogMessage | None:
        """The semnet message of one input message (None: not one semnet reads); ``prepared``:
        the message decoded and normalised already (:meth:`prepare_scans`)."""
        copied = self.copied.get(topic)
        if copied is not None:
            return LogMessage(copied, t_ns, data=data, origin=self.source)
        b = self.by_topic.get(topic)
        if b is None:
            return None
        out_topic = b.out_topic if b.role else topic
        if b.decode is None and not (self.merge_gripper and b.role == "cmd"):
            return LogMessage(out_topic, t_ns, data=data, origin=self.source)
        c = b.channel
        try:  # the decoders raise ValueError for a payload that is not a valid message of its type
            if prepared is not None:
                decoded, msg = prepared
            else:
                decoded = (
                    b.decode(data)
                    if b.decode is not None
                    else LogMessage(topic, t_ns, data=data, origin=self.source).msg
                )
                msg = b.normalise(decoded) if b.normalise is not None else decoded
            if b.role == "scan" and b.normalise is not None:
                self.scan_frame = str(getattr(getattr(decoded, "header", None), "frame_id", ""))
        except (LookupError, ValueError, TypeError, AttributeError) as exc:
            raise LogFormatError(
                f"{c.topic} ({c.msgtype or 'no type'}, {c.encoding}) at {t_ns / NS_PER_S:.3f} s: {exc}", self.source
            ) from None
        if b.role == "gripper":
            previous, self.gripper = self.gripper, msg["gripper"]
            cmd = {**self.velocities, "gripper": self.gripper}
            if previous is not None and previous != self.gripper:
                cmd["action"] = GRASP if self.gripper == "closed" else RELEASE
            return LogMessage(CMD_TOPIC, t_ns, cmd, origin=self.source, finite=self.cmd_finite)
        if b.role == "cmd" and self.merge_gripper:
            self.velocities = {k: msg[k] for k in ("linear", "angular") if k in msg}
            if self.gripper is not None:
                msg = {**msg, "gripper": self.gripper}
        return LogMessage(out_topic, t_ns, msg, origin=self.source, finite=b.normalise is not None)
