"""semnet: learning high-level robot behaviours from demonstration through semantic networks."""

from semnet_cli._version import __version__

__all__ = ["__version__"]
