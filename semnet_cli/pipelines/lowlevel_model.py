"""The low-level model of a network, for ``perform`` and the closed loop (docs/model.md §7).

The network file stores it in its ``low_level`` block and its contexts' ``psl`` blocks
(:mod:`semnet_cli.lowlevel.model`); the controller needs a library for every context.
:func:`load_network_checked` reads a network file and every such block exactly as
``perform`` will (:meth:`LowLevelModel.from_dict`), so that ``validate`` finds a broken
block and ``perform`` refuses it before any output file exists.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from semnet_cli.core.network import Network
from semnet_cli.core.network_file import network_from_document
from semnet_cli.errors import SemnetError
from semnet_cli.io.yamlfile import YamlDocument, load_yaml
from semnet_cli.lowlevel.model import LowLevelModel


def network_low_level(network: Network) -> LowLevelModel | None:
    """The low-level model of a network whose every context has a PSL library, else None."""
    if network.low_level is None or not network.contexts:
        return None
    if any(ctx.psl is None for ctx in network.contexts.values()):
        return None
    data = {"low_level": network.low_level, "psl": {name: ctx.psl for name, ctx in network.contexts.items()}}
    return LowLevelModel.from_dict(data, network.params.rate, network.source)


def check_low_level(network: Network, doc: YamlDocument | None = None) -> None:
    """Read every low-level block of ``network`` as ``perform`` reads it; a broken one is a
    one-line error at the block's line (``doc``: the file, for the lines)."""

    def line(*keys: Any) -> int | None:
        return doc.line(*keys) if doc is not None else None

    with_psl = [name for name, ctx in network.contexts.items() if ctx.psl is not None]
    if network.low_level is None:
        if with_psl:
            raise SemnetError(
                f"context {with_psl[0]!r} has a psl block but the file has no low_level block (its event coding)",
                network.source,
                line("contexts", with_psl[0], "psl"),
            )
        return
    blocks = [((), {}), *(((name,), {name: network.contexts[name].psl}) for name in with_psl)]
    for where, psl in blocks:
        try:
            LowLevelModel.from_dict({"low_level": network.low_level, "psl": psl}, network.params.rate, network.source)
        except SemnetError as exc:
            place = line("contexts", where[0], "psl") if where else line("low_level")
            raise SemnetError(exc.message, network.source, place) from None


def load_network_checked(path: str | Path) -> Network:
    """Read a network file (once) and check its low-level blocks (module docstring)."""
    doc = load_yaml(path)
    network = network_from_document(doc)
    check_low_level(network, doc)
    return network
