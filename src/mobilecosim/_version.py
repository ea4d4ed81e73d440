"""The installed distribution's version (``0.0.0+unknown`` in a source tree that is not installed): one place that
every layer may import, so that nothing inside the package imports the public facade ``mobilecosim``."""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("mobilecosim")
except PackageNotFoundError:  # pragma: no cover - running from a source tree without install
    __version__ = "0.0.0+unknown"
