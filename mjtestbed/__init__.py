"""mjtestbed: observer-based robust/adaptive controllers from four papers, held against physics."""

__version__ = "0.1.0"
