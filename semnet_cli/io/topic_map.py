"""The topic map (docs/model.md §8): which of a robot's topics feeds which of semnet's inputs.

semnet perceives through five *roles*: ``rfid`` (tag reads), ``cmd`` (motor commands),
``scan`` (the laser), ``pose`` and ``gripper``. A robot publishes them under its own topic
names and message types; the map says where each role is found, so that a bag recorded
with ``ros2 bag record`` is read as it is, without a converter. It has three layers, each
overriding the one before: the built-in defaults (ROS conventions, :data:`DEFAULT_TOPICS`),
a map file (``--topics MAP.yaml``) and ``--topic ROLE=TOPIC`` options.

A map file names, per role, its topic and optionally the message type it applies to and
the fields that carry each of semnet's values (for custom messages)::

    semnet: 1
    kind: topic-map
    rfid:
      topic: /reader/tags
      type: acme_msgs/msg/TagReads      # optional: checked against the bag
      fields:
        tags: ids                       # a string[] (or one string of tags)
        strength: {field: rssi, range: [-80, -30]}   # rescaled linearly onto [0, 1]
    cmd: /base/cmd_vel                  # the short form: only the topic (a built-in type)
    gripper: null                       # off: the role is not read

Why a map and not guessing by type: a robot may publish two LaserScans or two Twists
(a tele-operator's and the planner's); only the user knows which one the tutor's commands
are. The map used is stored in every session record, so a session says where its inputs
came from.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from semnet_cli.errors import InputFileError, ParameterError, ProblemList, SemnetError
from semnet_cli.io.topics import CMD_TOPIC, POSE_TOPIC, RFID_TOPIC, SCAN_TOPIC
from semnet_cli.io.yamlfile import YamlDocument, load_yaml

#: semnet's inputs, in the order they are listed.
ROLES = ("rfid", "cmd", "scan", "pose", "gripper")

#: The semnet topic each role's messages are written to (docs/model.md §8). The gripper
#: state is not a topic of its own in semnet's logs: it is the ``gripper`` field of /cmd.
ROLE_TOPICS = {"rfid": RFID_TOPIC, "cmd": CMD_TOPIC, "scan": SCAN_TOPIC, "pose": POSE_TOPIC, "gripper": CMD_TOPIC}

#: Built-in topics of each role, tried in order (the first the input has is used): semnet's
#: own names first, then the ROS conventions (/cmd_vel for Twist, /odom for Odometry).
DEFAULT_TOPICS: dict[str, tuple[str, ...]] = {
    "rfid": ("/rfid",),
    "cmd": ("/cmd", "/cmd_vel"),
    "scan": ("/scan",),
    "pose": ("/pose", "/odom"),
    "gripper": ("/gripper",),
}

#: The values each role's custom field map may name (``fields:``), and the ones it must.
ROLE_FIELDS: dict[str, tuple[str, ...]] = {
    "rfid": ("tags", "strength"),
    "cmd": ("linear", "angular", "gripper", "action"),
    "scan": ("ranges", "angle_min", "angle_increment", "range_max"),
    "pose": ("x", "y", "theta", "room"),
    "gripper": ("state",),
}
REQUIRED_FIELDS: dict[str, tuple[str, ...]] = {
    "rfid": ("tags",),
    "cmd": (),
    "scan": ("ranges",),
    "pose": (),
    "gripper": ("state",),
}

MAP_KIND = "topic-map"
#: How a map file is named among a map's sources (``--topics PATH``).
TOPICS_SOURCE = "--topics "

#: ``--time``: a message's time is its record time (the default), or its header stamp
#: (docs/model.md §8: for types with a ``std_msgs/Header``; the publish time, else the
#: record time, for the others).
RECORD, HEADER = "record", "header"
TIME_CHOICES = (RECORD, HEADER)


@dataclass(frozen=True)
class FieldSpec:
    """Where one of semnet's values is found in a message: a dotted field path, and for
    ``strength`` optionally the ``range`` [lo, hi] rescaled linearly onto [0, 1]."""

    path: tuple[str, ...]
    scale: tuple[float, float] | None = None
    line: int | None = None  #: its line in the map file

    def to_json(self) -> Any:
        dotted = ".".join(self.path)
        return dotted if self.scale is None else {"field": dotted, "range": list(self.scale)}


@dataclass(frozen=True)
class RoleMap:
    """One role of the map: its candidate topics (empty: off), and an optional custom type
    and field map. ``explicit``: the user named the topic, so its absence is an error."""

    role: str
    topics: tuple[str, ...]
    explicit: bool = False
    msgtype: str | None = None
    fields: dict[str, FieldSpec] | None = None
    origin: str = "default"  #: where this entry came from: default, a map file (FILE:LINE), or --topic
    line: int | None = None
    path: str | None = None

    def to_json(self) -> dict[str, Any]:
        out: dict[str, Any] = {"topics": list(self.topics)}
        if self.msgtype:
            out["type"] = self.msgtype
        if self.fields is not None:
            out["fields"] = {name: spec.to_json() for name, spec in self.fields.items()}
        return out


@dataclass(frozen=True)
class TopicMap:
    """The whole map: one :class:`RoleMap` per role, and ``time``, the ``--time`` choice.

    ``time`` is :data:`RECORD` (the default: a message is taken at its record time) or
    :data:`HEADER` (at its header stamp, docs/model.md §8); every reader of raw messages
    takes its times by it, so a command that gets the map gets the choice with it."""

    roles: dict[str, RoleMap] = field(default_factory=dict)
    sources: tuple[str, ...] = ("default",)  #: the layers it was built from
    time: str = RECORD  #: which time a message is taken at (:data:`TIME_CHOICES`)

    def __getitem__(self, role: str) -> RoleMap:
        return self.roles[role]

    def to_json(self) -> dict[str, Any]:
        """The map as stored in a session record (roles in :data:`ROLES` order; the time
        choice only when it is not the default, so that records of record-time runs keep
        their bytes)."""
        out: dict[str, Any] = {
            "sources": list(self.sources),
            "roles": {role: self.roles[role].to_json() for role in ROLES},
        }
        if self.time != RECORD:
            out["time"] = self.time
        return out

    def to_record(self) -> str:
        return json.dumps(self.to_json(), sort_keys=True)

    @property
    def is_default(self) -> bool:
        return self.sources == ("default",)

    @property
    def files(self) -> list[str]:
        """The map files it was read from (``--topics``): inputs of the command, which no
        output may overwrite."""
        return [s[len(TOPICS_SOURCE) :] for s in self.sources if s.startswith(TOPICS_SOURCE)]


def default_map() -> TopicMap:
    """The built-in map: :data:`DEFAULT_TOPICS`, built-in message types only."""
    return TopicMap({role: RoleMap(role, DEFAULT_TOPICS[role]) for role in ROLES})


def _check_topic(topic: str, where: str, path: str | None = None, line: int | None = None) -> str:
    """The topic name, stripped; a bad one is an InputFileError in a map file (``path``),
    a ParameterError in a ``--topic`` option."""
    topic = topic.strip()
    if topic and (not topic.startswith("/") or any(c.isspace() for c in topic)):
        kind: type[SemnetError] = InputFileError if path is not None else ParameterError
        raise kind(f"{where}: a topic is a name starting with '/', got {topic!r}", path, line)
    return topic


def parse_topic_option(option: str) -> tuple[str, str]:
    """``ROLE=TOPIC`` of a ``--topic`` option (an empty TOPIC switches the role off)."""
    role, sep, topic = option.partition("=")
    role = role.strip()
    if not sep:
        raise ParameterError(f"--topic {option}: give ROLE=TOPIC, e.g. --topic rfid=/reader/tags")
    if role not in ROLES:
        raise ParameterError(f"--topic {option}: unknown role {role!r} (roles: {', '.join(ROLES)})")
    return role, _check_topic(topic, f"--topic {option}")


def build_topic_map(
    options: list[str] | None = None, map_file: str | Path | None = None, time: str = RECORD
) -> TopicMap:
    """The map of a command: defaults, then ``--topics`` (a map file), then ``--topic``
    options; ``time`` is ``--time`` (:data:`TIME_CHOICES`)."""
    if time not in TIME_CHOICES:
        raise ParameterError(f"--time {time}: give record or header")
    topic_map = replace(default_map(), time=time)
    if map_file is not None:
        topic_map = replace(load_topic_map(map_file, topic_map), time=time)
    if options:
        roles = dict(topic_map.roles)
        for option in options:
            role, topic = parse_topic_option(option)
            roles[role] = replace(roles[role], topics=(topic,) if topic else (), explicit=True, origin="--topic")
        topic_map = TopicMap(roles, (*topic_map.sources, *(f"--topic {o}" for o in options)), time)
    return topic_map


def _field_spec(value: Any, role: str, name: str, problems: ProblemList, line: int | None) -> FieldSpec | None:
    where = f"{role}.fields.{name}"
    scale: tuple[float, float] | None = None
    if isinstance(value, dict):
        unknown = sorted(set(value) - {"field", "range"})
        if unknown:
            problems.add(line, f"{where}: unknown key {unknown[0]!r} (keys: field, range)")
            return None
        rng = value.get("range")
        if rng is not None:
            if name != "strength":
                problems.add(line, f"{where}: only strength takes a range (its values rescaled onto [0, 1])")
                return None
            if (
                not isinstance(rng, list)
                or len(rng) != 2
                or not all(isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) for v in rng)
                or rng[0] == rng[1]
            ):
                problems.add(line, f"{where}: range must be [lo, hi], two different numbers, got {rng!r}")
                return None
            scale = (float(rng[0]), float(rng[1]))
        value = value.get("field")
    if not isinstance(value, str) or not value.strip() or any(not part for part in value.strip().split(".")):
        problems.add(line, f"{where}: give the message field as a dotted name (e.g. ids, pose.position.x)")
        return None
    return FieldSpec(tuple(value.strip().split(".")), scale, line)


def is_topic_map_document(doc: YamlDocument) -> bool:
    """Whether parsed YAML is a topic map: it says ``kind: topic-map``, or says no kind, has
    no ontology's ``nodes`` and names a role (a misspelt role beside it is then reported
    as the map's problem, not as an ontology's)."""
    data = doc.data
    if not isinstance(data, dict):
        return False
    if "kind" in data:
        return bool(data["kind"] == MAP_KIND)
    return "nodes" not in data and any(role in data for role in ROLES)


def load_topic_map(path: str | Path, base: TopicMap | None = None) -> TopicMap:
    """Read a map file (module docstring) over ``base`` (the defaults); every problem is
    reported at once, each with its line."""
    return topic_map_from_document(load_yaml(path), base, str(path))


def topic_map_from_document(doc: YamlDocument, base: TopicMap | None = None, path: str | None = None) -> TopicMap:
    """:func:`load_topic_map` on a file already read (once, so that a pipe can be given
    too); ``path`` is the file's name as the user gave it (default: the document's)."""
    p = doc.path if path is None else path
    problems = ProblemList(p)
    for key_path, dup_line in doc.duplicates:
        problems.add(dup_line, f"duplicate key {'.'.join(map(str, key_path))}")
    data = doc.data
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise InputFileError("a topic map is a mapping from roles (rfid, cmd, scan, pose, gripper) to topics", p, 1)
    roles = dict((base or default_map()).roles)
    kind = data.get("kind", MAP_KIND)
    if kind != MAP_KIND:
        problems.add(doc.line("kind"), f"kind must be {MAP_KIND!r}, got {kind!r}")
    if data.get("semnet", 1) != 1:
        problems.add(doc.line("semnet"), f"semnet: format version must be 1, got {data.get('semnet')!r}")
    for role, entry in data.items():
        if role in ("semnet", "kind"):
            continue
        line = doc.line(role)
        if role not in ROLES:
            problems.add(line, f"unknown role {role!r} (roles: {', '.join(ROLES)})")
            continue
        where = f"{role}"
        if entry is None or isinstance(entry, str):
            topic = _check_topic(entry or "", where, p, line)
            roles[role] = RoleMap(role, (topic,) if topic else (), True, origin=f"{p}:{line}", line=line, path=p)
            continue
        if not isinstance(entry, dict):
            problems.add(line, f"{where}: give a topic, or a mapping with topic, type and fields")
            continue
        unknown = sorted(set(entry) - {"topic", "type", "fields"})
        if unknown:
            problems.add(doc.line(role, unknown[0]), f"{where}: unknown key {unknown[0]!r} (keys: topic, type, fields)")
            continue
        topic_value = entry.get("topic")
        if not isinstance(topic_value, str) or not topic_value.strip():
            problems.add(doc.line(role, "topic"), f"{where}: topic: give the topic name, e.g. /reader/tags")
            continue
        try:
            topic = _check_topic(topic_value, where, p, doc.line(role, "topic"))
        except InputFileError as exc:
            problems.add(exc.line, exc.message)
            continue
        msgtype = entry.get("type")
        if msgtype is not None and (not isinstance(msgtype, str) or msgtype.count("/") not in (1, 2)):
            problems.add(doc.line(role, "type"), f"{where}: type must be a ROS type name like pkg/msg/Name")
            continue
        fields: dict[str, FieldSpec] | None = None
        raw_fields = entry.get("fields")
        if raw_fields is not None:
            if not isinstance(raw_fields, dict) or not raw_fields:
                problems.add(doc.line(role, "fields"), f"{where}: fields: map semnet's values to message fields")
                continue
            fields = {}
            for name, value in raw_fields.items():
                fline = doc.line(role, "fields", name)
                if name not in ROLE_FIELDS[role]:
                    problems.add(
                        fline, f"{where}: no value {name!r} (the {role} values: {', '.join(ROLE_FIELDS[role])})"
                    )
                    continue
                spec = _field_spec(value, role, name, problems, fline)
                if spec is not None:
                    fields[name] = spec
            missing = [name for name in REQUIRED_FIELDS[role] if name not in raw_fields]
            if missing:
                problems.add(doc.line(role, "fields"), f"{where}: fields must name {', '.join(missing)}")
        roles[role] = RoleMap(role, (topic,), True, msgtype or None, fields, origin=f"{p}:{line}", line=line, path=p)
    problems.raise_if_any()
    sources = (base.sources if base is not None else ("default",)) + (f"{TOPICS_SOURCE}{p}",)
    return TopicMap(roles, sources)
