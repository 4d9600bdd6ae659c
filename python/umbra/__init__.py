"""Umbra from Python: captures in tal's layout as numpy arrays, the simulator, reconstruction and
evaluation (docs/python.md). Everything is implemented in the C++ extension ``umbra._umbra``."""
from ._umbra import *  # noqa: F401,F403
from ._umbra import Error, __version__  # noqa: F401
