"""tribodem: contact electrification of non-spherical particles in DEM.

SI units throughout (m, kg, s, C, V, Pa).
"""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("tribodem")
except PackageNotFoundError:  # running from a source tree without install
    __version__ = "0.0.0+unknown"

__all__ = ["__version__"]
