"""sweepmps solver: the improved MPS method (Tian & Wan, MPSGPU-SJTU) on NumPy or CuPy."""

from .backend import BACKENDS, make_backend
from .config import CaseConfig, ConfigError, config_from_dict
from .simulation import InstabilityError, Series, Simulation, tank_motion

__all__ = ["BACKENDS", "CaseConfig", "ConfigError", "InstabilityError", "Series", "Simulation", "config_from_dict",
           "make_backend", "tank_motion"]
