"""Hand-made raw sensor logs for the tests: steady RFID reads, written as real MCAP files."""

from __future__ import annotations

from pathlib import Path

from semnet_cli.io.mcap_log import LogWriter
from semnet_cli.io.messages import NS_PER_S

T0_NS = 1_700_000_000 * NS_PER_S  # an arbitrary absolute start, as a robot clock would give


def write_raw_log(
    path: Path,
    tags: list[str],
    seconds: float,
    scan_hz: float = 10.0,
    cmd: str | None = "forward",
    start_ns: int = T0_NS,
    strength: list[float] | None = None,
) -> Path:
    """Steady reads of ``tags`` every 1/scan_hz s for ``seconds``, plus /cmd, /scan and /pose."""
    period = round(NS_PER_S / scan_hz)
    count = round(seconds * scan_hz)
    with LogWriter(path) as log:
        for k in range(count + 1):
            t = start_ns + k * period
            rfid = {"tags": list(tags)}
            if strength is not None:
                rfid["strength"] = list(strength)
            log.write("/rfid", t, rfid)
            if cmd is not None:
                log.write("/cmd", t, {"linear": 0.2, "angular": 0.0, "gripper": "open", "action": cmd})
            log.write(
                "/scan", t, {"ranges": [1.0, 2.0, 3.0], "angle_min": -1.0, "angle_increment": 1.0, "range_max": 5.0}
            )
            log.write("/pose", t, {"x": 0.1 * k, "y": 0.0, "theta": 0.0, "room": "living_room"})
    return path


ROOM_AND_SOFA = ["E200-1001", "E200-2001"]
BLUE_BOX = "E200-0001"
RED_BALL = "E200-0002"
