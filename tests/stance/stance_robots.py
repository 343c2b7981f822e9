"""Shared helpers of the stance tests: the robots (loaded once per session) and their foot frames."""

import functools

import stridyn

FEET = {"solo12": ("FL_FOOT", "FR_FOOT", "HL_FOOT", "HR_FOOT"),
        "anymal": ("LF_FOOT", "LH_FOOT", "RF_FOOT", "RH_FOOT"),
        "strider": ("leg1_foot", "leg2_foot", "leg3_foot")}


@functools.lru_cache(maxsize=None)
def description(name: str):
    """The loaded robot ``name`` (one load per test session)."""
    return stridyn.load(name)
