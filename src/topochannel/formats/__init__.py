"""File formats: reading and writing scenarios. Sits at the edge; the core never imports it."""

from .scenario_json import (
    FORMAT,
    VERSION,
    ScenarioFormatError,
    load_scenario,
    save_scenario,
    scenario_from_dict,
    scenario_to_dict,
)

__all__ = ["FORMAT", "VERSION", "ScenarioFormatError", "load_scenario", "save_scenario", "scenario_from_dict",
           "scenario_to_dict"]
