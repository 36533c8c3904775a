"""The look shared by every output format: fill colours of activation and wrapped labels."""

from __future__ import annotations

import importlib
from types import ModuleType
from typing import Any

import numpy as np

from semnet_cli.errors import SemnetError

CMAP = "YlOrRd"  #: matplotlib colormap of activation (white at 0, dark red at the largest value drawn)
CMAP_FROM = 0.12  #: where in CMAP the smallest non-zero value starts (its first shades are too pale to see)
#: How to install the ``plot`` extra: from the checkout (no package of this name on the index is this project).
PLOT_EXTRA = "pip install -e '.[plot]' in semnet's checkout, or make install there (every extra)"
INHIBIT_COLOR = "#c0392b"  #: inhibitors and ``inhibits`` links (docs/model.md §9), drawn with a flat bar head


def plotting_module(name: str) -> ModuleType:
    """Import matplotlib or networkx (the ``plot`` extra), or a one-line error saying how to install them.

    The core of semnet does not need them; only ``semnet show`` does."""
    try:
        return importlib.import_module(name)
    except ImportError:
        raise SemnetError(f"semnet show needs {name.split('.')[0]}, part of the plot extra: {PLOT_EXTRA}") from None


def activation_colormap() -> Any:
    """The colour map of fills and of the colour bar: CMAP from CMAP_FROM to its end."""
    colors = plotting_module("matplotlib.colors")
    base = plotting_module("matplotlib").colormaps[CMAP]
    return colors.ListedColormap(base(np.linspace(CMAP_FROM, 1.0, 256)), name=f"{CMAP}_semnet")


def fill_color(value: float | None, vmax: float = 1.0) -> str:
    """Fill colour of an activation: white at 0, the colour map's darkest at ``vmax`` (the
    largest value drawn, so that the colour bar covers every value)."""
    if value is None or value <= 0:
        return "#ffffff"
    to_hex = plotting_module("matplotlib.colors").to_hex
    return str(to_hex(activation_colormap()(min(1.0, value / vmax))))


def text_color(fill: str) -> str:
    """Black or white, whichever reads better on ``fill`` (its relative luminance, WCAG)."""
    rgb = plotting_module("matplotlib.colors").to_rgb(fill)
    linear = [c / 12.92 if c <= 0.04045 else ((c + 0.055) / 1.055) ** 2.4 for c in rgb]
    luminance = 0.2126 * linear[0] + 0.7152 * linear[1] + 0.0722 * linear[2]
    return "white" if luminance < 0.18 else "black"


def wrap_label(label: str, width: int = 9) -> str:
    """Break a multi-word label into lines of about ``width`` characters (to fit in a node)."""
    lines: list[str] = []
    for word in label.split():
        if lines and len(lines[-1]) + 1 + len(word) <= width:
            lines[-1] += " " + word
        else:
            lines.append(word)
    return "\n".join(lines) or label
