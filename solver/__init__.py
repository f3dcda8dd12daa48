"""sweepmps solver: the improved MPS method (Tian & Wan, MPSGPU-SJTU) on NumPy or CuPy."""

from .backend import make_backend
from .protocol import BACKENDS, Backend
from .config import CaseConfig, ConfigError, config_from_dict
from .driver import EverySample, Run, SampleInterval, Series, TimeInterval, run
from .simulation import InstabilityError, Simulation, tank_motion

__all__ = ["BACKENDS", "Backend", "CaseConfig", "ConfigError", "EverySample", "InstabilityError", "Run",
           "SampleInterval", "Series", "Simulation", "TimeInterval", "config_from_dict", "make_backend", "run",
           "tank_motion"]
