"""Parameters of the motion cueing (classical wash-out) and of the host / command-filter side
of the drive circuit: the ``[cueing]`` table of a platform file.

Quantity fields take pint strings and hold SI floats (hydroservo.design.quantity, as the design
schema does); unknown keys are errors (``extra='forbid'``).  Per-axis lists are
``[x, y, z]`` (surge, sway, heave) for the translational channel and ``[roll, pitch, yaw]`` for
the rotational channel, in the platform frames (x forward, y left, z up; docs/platform.md).

Angular (break) frequencies are stored in rad/s.  Both ``"2.5 rad/s"`` and ``"0.4 Hz"`` are
accepted: a value in Hz (cycles per second) is multiplied by 2 pi, so ``"1 Hz"`` is 6.283 rad/s
(pint alone would read it as 1 rad/s because it treats the radian as 1).

Default values are assumptions, marked so in each description: the classical parameters are of
the size used in the classical-algorithm literature (Reid & Nahon, UTIAS Report 296, 1985;
Conrad & Schmidt, NASA CR-1601, 1970); the drive-side values (10 Hz fifth-order elliptic filter,
the 0.5 m/s^2 wash-out acceleration, the 0.6 m/s velocity) are seed 000 §6.6, §6.7 and §7.1.
See docs/cueing.md.
"""

from __future__ import annotations

import math
from typing import Annotated, Any, Literal

from pydantic import BeforeValidator, Field, field_validator, model_validator

from hydroservo import units
from hydroservo.design.base import Section
from hydroservo.design.quantity import UnitMeta, q, q_list
from hydroservo.errors import InputError


def _angular_frequency_parser(value: Any) -> float:
    try:
        hz = units.parse(value, "Hz")   # rad/s -> /2 pi; Hz stays
    except InputError as exc:
        raise ValueError(exc.expected) from None
    if hz <= 0:
        raise ValueError("must be greater than zero")
    return 2.0 * math.pi * hz


def _angular_frequency_list(value: Any) -> list[float]:
    if not isinstance(value, (list, tuple)) or not value:
        raise ValueError("must be a non-empty list of angular frequencies (e.g. '2.5 rad/s' or '0.4 Hz')")
    out = []
    for i, v in enumerate(value):
        try:
            out.append(_angular_frequency_parser(v))
        except ValueError as exc:
            raise ValueError(f"item {i} ({v!r}) {exc}") from None
    return out


#: list of angular frequencies, SI rad/s ("0.4 Hz" -> 2.513 rad/s)
OmegaList = Annotated[list[float], BeforeValidator(_angular_frequency_list), UnitMeta("rad/s")]
Omega = Annotated[float, BeforeValidator(_angular_frequency_parser), UnitMeta("rad/s")]


def _numbers(value: Any) -> list[float]:
    if not isinstance(value, (list, tuple)) or not value:
        raise ValueError("must be a non-empty list of numbers")
    out = []
    for i, v in enumerate(value):
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise ValueError(f"item {i} ({v!r}) must be a finite number")
        out.append(float(v))
    return out


NumberList = Annotated[list[float], BeforeValidator(_numbers)]


def _three(name: str, v: list[float]) -> list[float]:
    if len(v) != 3:
        raise ValueError(f"must list three values (one per axis), got {len(v)}")
    return v


class Translational(Section):
    """Translational channel, per axis [x, y, z]: scale, limit, high-pass filter."""

    scale: NumberList = Field([0.5, 0.5, 0.5], description="gain on the specific-force deviation from 1 g "
                                                           "(assumed, classical range 0.3-0.7)")
    limit: q_list("m/s**2") = Field([4.0, 4.0, 4.0], description="limit on the scaled specific-force deviation "
                                                                 "(assumed)")
    order: Literal[2, 3] = Field(3, description="high-pass order: 2 = s^2/(s^2+2 zeta wn s+wn^2); 3 adds s/(s+wb) "
                                                "so that a sustained cue washes out to zero displacement")
    frequency: OmegaList = Field([2.5, 2.5, 4.0], description="high-pass natural frequency wn (assumed, of the "
                                                              "size used by Reid & Nahon 1985)")
    damping: NumberList = Field([1.0, 1.0, 1.0], description="high-pass damping ratio zeta (assumed)")
    break_frequency: OmegaList = Field([0.25, 0.25, 0.4], description="first-order break wb of the third-order "
                                                                      "filter (assumed)")

    @field_validator("scale", "limit", "frequency", "damping", "break_frequency")
    @classmethod
    def _per_axis(cls, v, info):
        return _three(info.field_name, v)

    @field_validator("damping")
    @classmethod
    def _zeta(cls, v):
        if min(v) <= 0:
            raise ValueError("damping ratios must be greater than zero")
        return v


class Rotational(Section):
    """Rotational channel, per axis [roll, pitch, yaw]: scale, limit, high-pass on the Euler rates."""

    scale: NumberList = Field([0.5, 0.5, 0.5], description="gain on the aircraft angular rate (assumed)")
    limit: q_list("rad/s") = Field([0.5, 0.5, 0.5], description="limit on the scaled angular rate (assumed)")
    order: Literal[1, 2] = Field(2, description="high-pass order on the Euler rates: 1 = s/(s+wn), "
                                                "2 = s^2/(s^2+2 zeta wn s+wn^2)")
    frequency: OmegaList = Field([1.0, 1.0, 1.0], description="high-pass natural frequency wn (assumed)")
    damping: NumberList = Field([1.0, 1.0, 1.0], description="high-pass damping ratio (order 2; assumed)")

    @field_validator("scale", "limit", "frequency", "damping")
    @classmethod
    def _per_axis(cls, v, info):
        return _three(info.field_name, v)


class Tilt(Section):
    """Tilt coordination: the low-frequency part of the surge / sway specific force rendered by
    tilting the platform so that gravity supplies it."""

    enabled: bool = Field(True, description="use tilt coordination")
    frequency: Omega = Field(5.0, description="natural frequency of the second-order low-pass that smooths the "
                                              "rate-limited tilt (assumed)")
    damping: float = Field(1.0, ge=1.0, description="low-pass damping ratio, at least 1 so that the low-pass "
                                                    "cannot push the tilt rate over the limit (assumed 1)")
    rate_limit: q("rad/s") = Field(math.radians(3.0), description="tilt rate limit, below the semicircular-canal "
                                                                  "threshold (about 3 deg/s)")
    max_angle: q("rad") = Field(math.radians(15.0), description="largest tilt angle (assumed)")


class StrokeCheck(Section):
    """Inputs of the §6.6 cue-duration check (defaults: the actuator design's [performance])."""

    washout_acceleration: q("m/s**2") | None = Field(None, description="constant wash-out acceleration a_w "
                                                                       "(seed 000 §6.6: 0.5 m/s^2)")
    leg_velocity_limit: q("m/s") | None = Field(None, description="actuator velocity limit (seed 000 §6.6: 0.6 m/s)")


class Drive(Section):
    """Host computer and command filter, seed 000 §6.7 / §7.1."""

    frame_rate: q("Hz") = Field(30.0, description="host computer frame (iteration) rate (assumed; 30 or 60 Hz)")
    compute_delay_frames: float = Field(1.0, ge=0, description="frames between sampling the input and writing the "
                                                               "D/A (assumed one frame of computation)")
    bits: int = Field(12, ge=2, le=32, description="D/A converter resolution (assumed)")
    position_full_scale: q_list("m") = Field([1.0, 1.0, 1.0], description="D/A full scale (+-) of the x, y, z "
                                                                          "commands (assumed)")
    angle_full_scale: q_list("rad") = Field([0.6, 0.6, 0.6], description="D/A full scale (+-) of the roll, pitch, "
                                                                         "yaw commands (assumed)")
    acceleration_full_scale: q_list("m/s**2") = Field([10.0, 10.0, 10.0], description="full scale of the x, y, z "
                                                                                      "acceleration commands (assumed)")
    angular_acceleration_full_scale: q_list("rad/s**2") = Field([10.0, 10.0, 10.0], description="full scale of the "
                                                                 "angular acceleration commands (assumed)")
    filter: Literal["elliptic", "none"] = Field("elliptic", description="command filter in the analog outputs")
    filter_order: int = Field(5, ge=1, le=10, description="elliptic filter order (seed 000 §6.7: fifth order)")
    cutoff: q("Hz") = Field(10.0, description="filter pass-band edge (seed 000 §7.1: 10 Hz; §6.7: 20 Hz)")
    passband_ripple: q("") = Field(0.5, description="pass-band ripple, dB (assumed; the seed does not give it)")
    stopband_attenuation: q("") = Field(40.0, description="minimum stop-band attenuation, dB (assumed)")

    @field_validator("position_full_scale", "angle_full_scale", "acceleration_full_scale",
                     "angular_acceleration_full_scale")
    @classmethod
    def _per_axis(cls, v, info):
        v = _three(info.field_name, v)
        if min(v) <= 0:
            raise ValueError("full scales must be greater than zero")
        return v

    @model_validator(mode="after")
    def _filter_spec(self):
        if self.filter == "elliptic" and self.stopband_attenuation <= self.passband_ripple:
            raise ValueError("stopband_attenuation must exceed passband_ripple (both in dB)")
        return self


class CueingConfig(Section):
    """The ``[cueing]`` table: classical wash-out parameters and the host / command-filter side."""

    pilot_offset: q_list("m") = Field([0.0, 0.0, 0.0], description="aircraft pilot reference point from the "
                                                                   "aircraft cg, body axes x fwd, y left, z up "
                                                                   "(where the input specific force is given)")
    motion_reference: Literal["origin", "pilot"] = Field(
        "pilot", description="point whose translation the wash-out drives: 'pilot' (the platform file's pilot "
                             "point; the origin translation is corrected for the rotation) or 'origin'")
    gravity: q("m/s**2") = Field(units.G_N, description="gravity")
    translational: Translational = Field(default_factory=Translational)
    rotational: Rotational = Field(default_factory=Rotational)
    tilt: Tilt = Field(default_factory=Tilt)
    stroke: StrokeCheck = Field(default_factory=StrokeCheck)
    drive: Drive = Field(default_factory=Drive)

    @field_validator("pilot_offset")
    @classmethod
    def _p(cls, v):
        return _three("pilot_offset", v)


def cueing_config(raw: dict | None = None) -> CueingConfig:
    """Validate a ``[cueing]`` dictionary (quantity strings) into a :class:`CueingConfig`;
    problems are raised as one :class:`hydroservo.errors.DesignFileError` naming every field."""
    from pydantic import ValidationError

    from hydroservo.design.loader import format_errors
    from hydroservo.errors import DesignFileError

    raw = raw or {}
    try:
        return CueingConfig.model_validate(raw)
    except ValidationError as exc:
        raise DesignFileError("[cueing]", format_errors(exc, raw, CueingConfig)) from None
