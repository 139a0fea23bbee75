"""The platform file: a six-degree-of-freedom synergistic motion platform in TOML.

A platform file describes the fixed base, the moving upper frame, the six legs
(each one a servo-actuator design file, referenced by a path relative to the
platform file and loaded with :func:`hydroservo.design.load_design`), the
payload (mass, inertia, centre of gravity), the pilot reference point and the
accelerometer positions.  The layout is the seed's: "a fixed triangular base
and moving upper frame connected at the vertices by six independent hydraulic
servojacks pivotted at both ends" (seed 000 §1).

Joint coordinates are given either explicitly (``geometry.base_joints`` and
``geometry.top_joints``, six points each) or with the usual joint-circle
parametrisation (``[geometry.base]`` / ``[geometry.top]``: radius, half-spacing
angle of each joint pair, angular position of the first pair, height).  With the
circles, leg ``i`` joins base joint ``i`` to top joint ``i`` in the classic 6-6
arrangement (pairs 120 degrees apart, the top pairs rotated 60 degrees from the
base pairs, each leg running to the nearer joint of the neighbouring top pair).

Frames (right-handed): base frame x forward (longitudinal, surge), y left
(lateral, sway), z up (vertical, heave), origin at the base joint circle centre.
The platform frame moves with the upper frame; at neutral it is parallel to
the base frame, ``neutral_height`` above it.  Attitude is roll (about x), pitch
(about y) and yaw (about z), applied as R = Rz(yaw) Ry(pitch) Rx(roll).  With
y left and z up a positive pitch puts the nose *down* and a positive yaw turns
the nose *left*; outputs label each direction in words.

Every quantity is a pint string converted to SI once, at load time (as the
design file does, hydroservo.design.quantity).  Unknown keys are errors with a
suggestion; every problem is reported at once (:class:`DesignFileError`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Annotated

import numpy as np
from pydantic import AfterValidator, Field, ValidationError, field_validator, model_validator

from hydroservo.design.acceptance import AcceptanceConfig
from hydroservo.design.base import Angle, Length, LengthNN, Mass, PositiveForce, Pressure, Section, SignedAngle, SignedLength
from hydroservo.design.cueing import CueingConfig
from hydroservo.design import load_design
from hydroservo.design.loader import format_errors
from hydroservo.design.quantity import q, q_list
from hydroservo.design.schema import CrossFieldError, Design
from hydroservo.errors import DesignFileError, InputError
from hydroservo.units import G_N


N_LEGS = 6


Point = q_list("m")


def _three(v: list[float]) -> list[float]:
    if len(v) != 3:
        raise ValueError(f"must have three coordinates [x, y, z], got {len(v)}")
    return v


#: a point [x, y, z] (length units), checked to have three coordinates
Point3 = Annotated[Point, AfterValidator(_three)]


class JointCircle(Section):
    """Six joints on a circle in pairs: pair k is centred at ``phase + 120 k`` degrees and its two
    joints sit ``half_angle`` either side of the centre (radius, half-spacing angle parametrisation)."""

    radius: Length = Field(description="joint circle radius")
    half_angle: Angle = Field(description="half the angular spacing of the two joints of a pair (< 60 deg)")
    phase: SignedAngle | None = Field(None, description="angular position of the first pair's centre "
                                                        "(default: base 0 deg, top 60 deg)")
    z: SignedLength = Field(0.0, description="height of the joint centres in their frame")

    @field_validator("half_angle")
    @classmethod
    def _half(cls, v):
        if v <= 0 or v >= math.pi / 3:
            raise ValueError("must lie between 0 and 60 deg")
        return v


class Geometry(Section):
    base: JointCircle | None = Field(None, description="base joint circle (or give base_joints)")
    top: JointCircle | None = Field(None, description="upper-frame joint circle, platform frame (or give top_joints)")
    base_joints: list[Point] | None = Field(None, description="six base joint centres [x, y, z] in the base frame")
    top_joints: list[Point] | None = Field(None, description="six upper joint centres [x, y, z] in the platform frame")
    neutral_height: Length | None = Field(None, description="height of the platform frame origin above the base frame "
                                                            "origin at neutral (default: legs at legs.length_neutral)")

    @model_validator(mode="after")
    def _one_way(self):
        problems = []
        for end, circle, joints in (("base", self.base, self.base_joints), ("top", self.top, self.top_joints)):
            if (circle is None) == (joints is None):
                problems.append((end, None, f"give exactly one of geometry.{end} (joint circle) or geometry.{end}_joints"))
            if joints is not None:
                if len(joints) != N_LEGS:
                    problems.append((f"{end}_joints", None, f"must list {N_LEGS} joints, got {len(joints)}"))
                for i, p in enumerate(joints):
                    if len(p) != 3:
                        problems.append((f"{end}_joints[{i}]", None, f"must have three coordinates [x, y, z], got {len(p)}"))
        if problems:
            raise CrossFieldError(problems)
        return self


class Scatter(Section):
    """Manufacturing differences between the six jacks (1 sigma), drawn once per platform from
    ``seed``: what makes a real platform's legs, and so its cross-axis motion, unequal."""

    valve_gain: q("", positive=False, nonnegative=True) = Field(0.0, description="relative spread of the servovalves' "
                                                                                 "flow gain (seed 000 Table 5.1: rated flow +/- 5 %)")
    friction: q("", positive=False, nonnegative=True) = Field(0.0, description="relative spread of the seal friction")
    length: q("m", positive=False, nonnegative=True) = Field(0.0, description="spread of the position transducers' zero "
                                                                              "(the leg length each loop holds)")
    seed: int = Field(0, description="random seed of the draw (the same seed, the same platform)")


class Legs(Section):
    """The six servo-actuators.  Lengths are pivot to pivot; each defaults to the actuator design's
    ``cylinder.pivot_length_*``."""

    actuator: str | list[str] = Field(description="actuator design file (path relative to the platform file), "
                                                  "or a list of six, one per leg")
    length_min: Length | None = Field(None, description="pivot-to-pivot length fully retracted (default: the design's)")
    length_neutral: Length | None = Field(None, description="pivot-to-pivot length at neutral (default: the design's)")
    length_max: Length | None = Field(None, description="pivot-to-pivot length fully extended (default: the design's)")
    functional_margin: LengthNN = Field(0.0, description="travel kept free at each end for the cushions / deceleration "
                                                         "region: functional limits are length_min + margin .. length_max - margin")
    rod_mass: Mass | None = Field(None, description="moving mass of the rod and piston (swings with the upper joint)")
    tube_mass: Mass | None = Field(None, description="mass of the cylinder tube (swings about the base joint)")
    rod_cg_from_top: LengthNN | None = Field(None, description="distance of the rod's centre of gravity from the upper joint")
    tube_cg_from_base: LengthNN | None = Field(None, description="distance of the tube's centre of gravity from the base joint")
    base_joint_max_angle: Angle | None = Field(None, description="largest angle of a leg from the base joint axis (z)")
    top_joint_max_angle: Angle | None = Field(None, description="largest angle of a leg from the upper joint axis (platform -z)")
    scatter: Scatter | None = Field(None, description="differences between the six jacks (valve gain, friction, "
                                                      "transducer zero); default: six identical jacks")
    bulk_modulus: Pressure | None = Field(None, description="effective bulk modulus of the oil in all six legs, in place of the "
                                                            "actuator designs' fluid.bulk_modulus (e.g. identified from measured "
                                                            "modes by `hydroservo platform identify`: entrained air, hose and seal "
                                                            "compliance lower it)")

    @field_validator("actuator")
    @classmethod
    def _six(cls, v):
        if isinstance(v, list) and len(v) != N_LEGS:
            raise ValueError(f"must be one path or a list of {N_LEGS} paths, got {len(v)}")
        return v


class Payload(Section):
    mass: Mass | None = Field(None, description="moving mass supported by the legs (give mass or weight)")
    weight: PositiveForce | None = Field(None, description="weight supported by the legs (mass = weight / gravity)")
    cg: Point = Field(description="centre of gravity [x, y, z] in the platform frame")
    inertia: q_list("kg*m**2") = Field(description="principal moments [Ixx, Iyy, Izz] about the cg, platform axes")
    products: q_list("kg*m**2") | None = Field(None, description="products of inertia [Ixy, Ixz, Iyz] (default 0)")
    gravity: q("m/s**2") = Field(G_N, description="gravity")
    includes_rods: bool = Field(False, description="the payload mass already includes the actuators' rods and pistons "
                                                   "(otherwise the coupled dynamics adds them at the upper joints)")

    @model_validator(mode="after")
    def _mass(self):
        problems = []
        if self.mass is None and self.weight is None:
            problems.append(("mass", None, "or payload.weight must be given"))
        if self.mass is not None and self.weight is not None:
            problems.append(("weight", self.weight, "cannot be given together with payload.mass; give one"))
        if len(self.cg) != 3:
            problems.append(("cg", None, f"must have three coordinates [x, y, z], got {len(self.cg)}"))
        if len(self.inertia) != 3:
            problems.append(("inertia", None, f"must list [Ixx, Iyy, Izz], got {len(self.inertia)} values"))
        elif min(self.inertia) < 0:
            problems.append(("inertia", None, "moments of inertia must not be negative"))
        if self.products is not None and len(self.products) != 3:
            problems.append(("products", None, f"must list [Ixy, Ixz, Iyz], got {len(self.products)} values"))
        if problems:
            raise CrossFieldError(problems)
        return self


class Pilot(Section):
    position: Point3 = Field(description="pilot reference point [x, y, z] in the platform frame")


class Accelerometer(Section):
    name: str = Field(description="accelerometer name")
    position: Point3 = Field(description="position [x, y, z] in the platform frame")


class PlatformFile(Section):
    title: str = Field(description="platform name")
    source: str = Field("", description="where the values come from")
    geometry: Geometry
    legs: Legs
    payload: Payload
    pilot: Pilot | None = None
    accelerometers: list[Accelerometer] = Field(default_factory=list)
    cueing: CueingConfig | None = None
    acceptance: AcceptanceConfig | None = None


@dataclass
class Platform:
    """A loaded platform: SI floats and numpy arrays, ready for the kinematics.

    ``base`` (6, 3): base joint centres in the base frame; ``top`` (6, 3): upper joint centres
    in the platform frame; ``neutral_height``: platform origin height at neutral; the leg
    limits (stop and functional); ``actuators``: the six loaded actuator designs (the same
    object where legs share a file), so that a channel can be attached to each leg later
    (``hydroservo.simulation.Channel.from_design(platform.actuators[i])``)."""

    title: str
    base: np.ndarray
    top: np.ndarray
    neutral_height: float
    length_min: float
    length_neutral: float
    length_max: float
    functional_margin: float
    payload_mass: float
    payload_cg: np.ndarray
    payload_inertia: np.ndarray
    gravity: float
    rod_mass: float | None
    tube_mass: float | None
    rod_cg_from_top: float | None
    tube_cg_from_base: float | None
    base_joint_max_angle: float | None
    top_joint_max_angle: float | None
    pilot: np.ndarray | None
    accelerometers: dict[str, np.ndarray]
    actuators: list[Design]
    actuator_paths: list[str]
    spec: PlatformFile
    bulk_modulus: float | None = None
    source_path: str = "<platform>"
    notes: list[str] = field(default_factory=list)

    @property
    def characteristic_length(self) -> float:
        """Mean radius of the upper joints about the platform origin: the length that makes the
        rotational columns of the Jacobian commensurate with the translational ones."""
        return float(np.mean(np.linalg.norm(self.top[:, :2], axis=1)))

    def limits(self, kind: str = "functional") -> tuple[float, float]:
        """Leg-length limits: ``"stop"`` (pivot lengths min/max) or ``"functional"`` (less the margin)."""
        if kind == "stop":
            return self.length_min, self.length_max
        if kind == "functional":
            return self.length_min + self.functional_margin, self.length_max - self.functional_margin
        raise InputError("limits", kind, "must be 'functional' or 'stop'")


def circle_joints(circle: JointCircle, default_phase: float, top: bool) -> np.ndarray:
    """Six joint centres of a joint circle.  Base pair k: phase + 120 k -/+ half_angle (joints 2k, 2k+1).
    Top: the leg from base joint 2k+1 goes to the near joint of the top pair at phase + 120 k
    (angle - half_angle) and the leg from base joint 2k+2 to its far joint (+ half_angle), so
    leg i lands on top joint i; this is the classic 6-6 synergistic arrangement."""
    ph = default_phase if circle.phase is None else circle.phase
    a = circle.half_angle
    ang = np.empty(N_LEGS)
    if not top:
        for k in range(3):
            c = ph + 2 * math.pi / 3 * k
            ang[2 * k], ang[2 * k + 1] = c - a, c + a
    else:
        # top pair k (centre ph + 120 k) takes legs 2k+1 (its -a joint) and 2k+2 (its +a joint)
        for k in range(3):
            c = ph + 2 * math.pi / 3 * k
            ang[(2 * k + 1) % 6], ang[(2 * k + 2) % 6] = c - a, c + a
    r = circle.radius
    return np.column_stack([r * np.cos(ang), r * np.sin(ang), np.full(N_LEGS, circle.z)])


def _neutral_height(base: np.ndarray, top: np.ndarray, length: float) -> float:
    """Height h of the platform origin at which the mean leg length equals ``length`` with the
    platform level and centred (solved by Newton on mean |p + a - b| = L)."""
    d_xy = top[:, :2] - base[:, :2]
    dz = top[:, 2] - base[:, 2]
    horiz2 = np.sum(d_xy**2, axis=1)
    if np.any(horiz2 >= length**2):
        raise InputError("geometry.neutral_height", "<from legs.length_neutral>",
                         f"cannot be found: a leg's horizontal span ({math.sqrt(horiz2.max()):.4g} m) is not shorter "
                         f"than the neutral length ({length:.4g} m)")
    h = float(np.mean(np.sqrt(length**2 - horiz2) - dz))
    for _ in range(50):
        lz = h + dz
        ls = np.sqrt(horiz2 + lz**2)
        f = ls.mean() - length
        dfdh = np.mean(lz / ls)
        step = f / dfdh
        h -= step
        if abs(step) < 1e-14:
            break
    return h


def actuator_masses(design: Design) -> tuple[float | None, float | None, float | None, float | None]:
    """(rod_mass, tube_mass, rod cg from the upper pin, tube cg from the lower pin) of one actuator.

    The masses follow the beam model of the design calculation (hydroservo.analysis.design_calc,
    seed 000 §2.3.2): given ``cylinder.rod_mass`` / ``tube_mass``, else material density x wall
    section x length.  The centres of gravity are assumed at mid-length of the rod and of the
    tube (uniform sections).  None where the design lacks the lengths."""
    from hydroservo.analysis.derived import actuator_masses as _masses

    tube_len, tube_mass, rod_mass = _masses(design)
    rod_cg = 0.5 * design.cylinder.rod_length if rod_mass is not None else None
    tube_cg = 0.5 * tube_len if tube_len is not None else None
    return rod_mass, tube_mass, rod_cg, tube_cg


def parse_platform(raw: dict, path: str = "<platform>", platform_dir: str | None = None) -> Platform:
    """Validate a platform dictionary (as read from TOML) and load its actuator designs
    (paths relative to ``platform_dir``).  Raises DesignFileError with every problem found."""
    try:
        spec = PlatformFile.model_validate(raw)
    except ValidationError as exc:
        raise DesignFileError(path, format_errors(exc, raw, PlatformFile)) from None
    base_dir = Path(platform_dir) if platform_dir else Path(".")
    paths = spec.legs.actuator if isinstance(spec.legs.actuator, list) else [spec.legs.actuator] * N_LEGS
    loaded: dict[str, Design] = {}
    problems: list[str] = []
    seen: set[str] = set()
    for rel in paths:
        full = str((base_dir / rel).resolve()) if not Path(rel).is_absolute() else rel
        if full in seen:
            continue
        seen.add(full)
        if not Path(full).is_file():
            problems.append(f"legs.actuator = {rel!r} is not a file (looked for {full})")
            continue
        try:
            loaded[full] = load_design(full)
        except DesignFileError as exc:
            problems.append(f"legs.actuator = {rel!r} does not load: " + "; ".join(exc.problems))
    if problems:
        raise DesignFileError(path, problems)
    full_paths = [str((base_dir / r).resolve()) if not Path(r).is_absolute() else r for r in paths]
    actuators = [loaded[p] for p in full_paths]
    cyl = actuators[0].cylinder
    lg = spec.legs

    def pick(name: str, own: float | None, design_value: float | None) -> float:
        if own is not None:
            return own
        if design_value is None:
            problems.append(f"legs.{name} is required: the actuator design gives no cylinder.pivot_{name}")
            return float("nan")
        return design_value

    lmin = pick("length_min", lg.length_min, cyl.pivot_length_min)
    lneu = pick("length_neutral", lg.length_neutral, cyl.pivot_length_neutral)
    lmax = pick("length_max", lg.length_max, cyl.pivot_length_max)
    if problems:
        raise DesignFileError(path, problems)
    if not (lmin < lneu < lmax):
        problems.append(f"legs.length_neutral = {lneu / 0.0254:.6g} in must lie between length_min = "
                        f"{lmin / 0.0254:.6g} in and length_max = {lmax / 0.0254:.6g} in")
    if 2 * lg.functional_margin >= lmax - lmin:
        problems.append(f"legs.functional_margin = {lg.functional_margin / 0.0254:.6g} in leaves no functional stroke "
                        f"(twice it must be less than {((lmax - lmin) / 0.0254):.6g} in)")
    g = spec.geometry
    base = np.asarray(g.base_joints, float) if g.base_joints is not None else circle_joints(g.base, 0.0, top=False)
    top = np.asarray(g.top_joints, float) if g.top_joints is not None else circle_joints(g.top, math.pi / 3, top=True)
    if problems:
        raise DesignFileError(path, problems)
    try:
        h0 = g.neutral_height if g.neutral_height is not None else _neutral_height(base, top, lneu)
    except InputError as exc:
        raise DesignFileError(path, [str(exc)]) from None
    pl = spec.payload
    mass = pl.mass if pl.mass is not None else pl.weight / pl.gravity
    ixx, iyy, izz = pl.inertia
    ixy, ixz, iyz = pl.products if pl.products is not None else (0.0, 0.0, 0.0)
    inertia = np.array([[ixx, -ixy, -ixz], [-ixy, iyy, -iyz], [-ixz, -iyz, izz]])
    if np.min(np.linalg.eigvalsh(inertia)) <= 0:
        raise DesignFileError(path, ["payload.inertia with payload.products is not positive definite"])
    notes = []
    rm, tm, rcg, tcg = actuator_masses(actuators[0])
    if lg.rod_mass is None and rm is not None:
        notes.append("legs.rod_mass from the actuator design (rod density x section x rod_length)")
    if lg.tube_mass is None and tm is not None:
        notes.append("legs.tube_mass from the actuator design (body density x wall section x tube length)")
    return Platform(
        title=spec.title, base=base, top=top, neutral_height=float(h0),
        length_min=lmin, length_neutral=lneu, length_max=lmax, functional_margin=lg.functional_margin,
        payload_mass=mass, payload_cg=np.asarray(pl.cg, float), payload_inertia=inertia, gravity=pl.gravity,
        rod_mass=lg.rod_mass if lg.rod_mass is not None else rm,
        tube_mass=lg.tube_mass if lg.tube_mass is not None else tm,
        rod_cg_from_top=lg.rod_cg_from_top if lg.rod_cg_from_top is not None else rcg,
        tube_cg_from_base=lg.tube_cg_from_base if lg.tube_cg_from_base is not None else tcg,
        base_joint_max_angle=lg.base_joint_max_angle, top_joint_max_angle=lg.top_joint_max_angle,
        pilot=np.asarray(spec.pilot.position, float) if spec.pilot is not None else None,
        accelerometers={a.name: np.asarray(a.position, float) for a in spec.accelerometers},
        actuators=actuators, actuator_paths=full_paths, spec=spec, source_path=path, notes=notes,
        bulk_modulus=lg.bulk_modulus,
    )


def load_platform(path: str | Path) -> Platform:
    """Read and validate a platform file and the actuator design(s) it references."""
    from hydroservo.design.toml_file import read_toml

    p = Path(path)
    return parse_platform(read_toml(p), str(p), str(p.parent))
