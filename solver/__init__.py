"""sweepmps solver: the improved MPS method (Tian & Wan, MPSGPU-SJTU) on NumPy or CuPy."""

from .backend import make_backend
from .protocol import BACKENDS, Backend
from .config import CaseConfig, ConfigError, config_from_dict
from .simulation import InstabilityError, Series, Simulation, tank_motion

__all__ = ["BACKENDS", "Backend", "CaseConfig", "ConfigError", "InstabilityError", "Series", "Simulation", "config_from_dict",
           "make_backend", "tank_motion"]
