"""``hydroservo platform``: the six-degree-of-freedom motion platform (hydroservo.platform).

The commands live in :mod:`hydroservo.cli.platform_analysis` (kinematics, envelope, modes,
identification, leg loads) and :mod:`hydroservo.cli.platform_motion` (coupled simulation,
motion cueing, acceptance tests); this module makes them one command group.
"""

from __future__ import annotations

from hydroservo.cli import platform_analysis as A
from hydroservo.cli import platform_motion as M
from hydroservo.cli.common import group

app = group("Six-degree-of-freedom motion platform: kinematics, envelope, hydraulic modes, coupled simulation.")

app.command("kinematics")(A.platform_kinematics)
app.command("envelope")(A.platform_envelope)
app.command("modes")(A.platform_modes)
app.command("identify")(A.platform_identify)
app.command("loads")(A.platform_loads)
app.command("simulate")(M.platform_simulate)
app.command("cue")(M.platform_cue)
app.command("test")(M.platform_test)
