"""semnet: learning high-level robot behaviours from demonstration through semantic networks."""

__version__ = "0.1.0"
