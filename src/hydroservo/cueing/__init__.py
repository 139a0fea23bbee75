"""Motion cueing for the six-degree-of-freedom platform (docs/cueing.md).

* the ``[cueing]`` parameters are a table of the platform file (:mod:`hydroservo.design.cueing`);
* :mod:`.motion`: aircraft motion (specific force, angular rate), CSV input, built-in manoeuvres;
* :mod:`.washout`: the classical wash-out (Reid & Nahon 1985) -> platform pose command, the
  motion felt at the pilot, and the seed 000 §6.6 stroke check;
* :mod:`.drive`: host frames, D/A quantisation, zero-order hold and the fifth-order elliptic
  command filter of seed 000 §6.7, with the latency of each stage;
* :mod:`.platform_run`: the cue run through the coupled platform simulation (what the pilot feels).
"""

from hydroservo.design.cueing import CueingConfig, cueing_config
from hydroservo.cueing.motion import MANOEUVRES, AircraftMotion, manoeuvre, parse_flight_csv, read_flight_csv, write_flight_csv
from hydroservo.cueing.washout import CueResult, StrokeCheckItem, cue, felt_motion, stroke_check, washout
from hydroservo.cueing.drive import DriveCommand, command_chain, command_from_cue, filter_spec, latency, latency_budget

__all__ = [
    "MANOEUVRES", "AircraftMotion", "CueResult", "CueingConfig", "DriveCommand", "StrokeCheckItem", "command_chain",
    "command_from_cue", "cue", "cueing_config", "felt_motion", "filter_spec", "latency", "latency_budget",
    "manoeuvre", "parse_flight_csv", "read_flight_csv", "stroke_check", "washout", "write_flight_csv",
]
