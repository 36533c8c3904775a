"""The low-level model of a network, for ``perform`` and the closed loop (docs/model.md §7).

The network file stores it in its ``low_level`` block and its contexts' ``psl`` blocks
(:mod:`semnet_cli.lowlevel.model`); the controller needs a library for every context.
"""

from __future__ import annotations

from semnet_cli.core.network import Network
from semnet_cli.lowlevel.model import LowLevelModel


def network_low_level(network: Network) -> LowLevelModel | None:
    """The low-level model of a network whose every context has a PSL library, else None."""
    if network.low_level is None or not network.contexts:
        return None
    if any(ctx.psl is None for ctx in network.contexts.values()):
        return None
    data = {"low_level": network.low_level, "psl": {name: ctx.psl for name, ctx in network.contexts.items()}}
    return LowLevelModel.from_dict(data, network.params.rate, network.source)
