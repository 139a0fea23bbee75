"""What every TOML file of hydroservo validates against: one base section and one set of
quantity types.

The design file (:mod:`.schema`), the platform file (:mod:`hydroservo.platform.geometry`),
its ``[cueing]`` and ``[acceptance]`` tables (:mod:`.cueing`, :mod:`.acceptance`) and the
measured-modes file (:mod:`hydroservo.platform.identify`) are pydantic models built from
:class:`Section` (an unknown key is an error, with the closest known one suggested by the
loader) and these types: a quantity string converted to SI once, at load, with its SI unit
kept for display (:func:`hydroservo.design.quantity.q`).  The suffix says the sign a type
accepts: none -- strictly positive; ``NN`` -- zero or more; ``Signed`` -- any.
"""

from __future__ import annotations

from pydantic import BaseModel, ConfigDict

from hydroservo.design.quantity import q


class Section(BaseModel):
    """A table of a hydroservo TOML file: unknown keys are errors."""

    model_config = ConfigDict(extra="forbid")


Length = q("m")
LengthNN = q("m", nonnegative=True)
SignedLength = q("m", positive=False)
Area = q("m**2")
AreaNN = q("m**2", nonnegative=True)
Volume = q("m**3", nonnegative=True)
Pressure = q("Pa")
PressureNN = q("Pa", nonnegative=True)
SignedPressure = q("Pa", positive=False)
Force = q("N", nonnegative=True)
PositiveForce = q("N")
SignedForce = q("N", positive=False)
Mass = q("kg")
Modulus = q("Pa")
Velocity = q("m/s")
Acceleration = q("m/s**2")
Frequency = q("Hz")
Flow = q("m**3/s")
Viscosity = q("Pa*s")
KinViscosity = q("m**2/s")
Density = q("kg/m**3")
Torque = q("N*m")
Current = q("A")
Time = q("s")
Temperature = q("K", us="degF")
Ratio = q("")
RatioNN = q("", nonnegative=True)
Stiffness = q("N/m", nonnegative=True)
Damping = q("N*s/m", nonnegative=True)
SmallAngleNN = q("rad", nonnegative=True, us="arcmin")  # alignment errors and tolerances
SmallSignedAngle = q("rad", positive=False, us="arcmin")
Angle = q("rad", nonnegative=True)  # joint and leg angles (shown in degrees)
SignedAngle = q("rad", positive=False)
