"""The names of the topics semnet reads and writes, in one place.

The raw topics are what a robot (or the simulator) logs: RFID reads, motor commands, laser
scans and (for the report only; semnet never perceives it) the pose. The ``/semnet/``
topics are what semnet adds: the activation of every node, each context's A_c and ratio,
and the low-level controller's action (docs/model.md §6-7).
"""

from __future__ import annotations

RFID_TOPIC = "/rfid"
CMD_TOPIC = "/cmd"
SCAN_TOPIC = "/scan"
POSE_TOPIC = "/pose"
#: The sensor and command topics of a raw log, in the order sessions register them.
RAW_TOPICS = (RFID_TOPIC, CMD_TOPIC, SCAN_TOPIC, POSE_TOPIC)

ACTIVATION_TOPIC = "/semnet/activation"
CONTEXTS_TOPIC = "/semnet/contexts"
ACTION_TOPIC = "/semnet/action"
