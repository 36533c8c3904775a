"""The look shared by every output format: fill colours of activation and wrapped labels."""

from __future__ import annotations

import importlib
from types import ModuleType

from semnet_cli.errors import SemnetError

CMAP = "YlOrRd"  #: matplotlib colormap of activation (white at 0, dark red at 1 or more)
PLOT_EXTRA = "pip install 'semnet[plot]'"


def plotting_module(name: str) -> ModuleType:
    """Import matplotlib or networkx (the ``plot`` extra), or a one-line error saying how to install them.

    The core of semnet does not need them; only ``semnet show`` does."""
    try:
        return importlib.import_module(name)
    except ImportError:
        raise SemnetError(f"semnet show needs {name.split('.')[0]}, part of the plot extra: {PLOT_EXTRA}") from None


def fill_color(value: float | None) -> str:
    """Fill colour of an activation (white at 0, the colormap's top at 1 or more)."""
    if value is None or value <= 0:
        return "#ffffff"
    colormap = plotting_module("matplotlib").colormaps[CMAP]
    to_hex = plotting_module("matplotlib.colors").to_hex
    return str(to_hex(colormap(0.12 + 0.88 * min(1.0, value))))


def wrap_label(label: str, width: int = 9) -> str:
    """Break a multi-word label into lines of about ``width`` characters (to fit in a node)."""
    lines: list[str] = []
    for word in label.split():
        if lines and len(lines[-1]) + 1 + len(word) <= width:
            lines[-1] += " " + word
        else:
            lines.append(word)
    return "\n".join(lines) or label
