"""Motion cueing on the simulated platform: aircraft motion -> wash-out -> host frames, D/A,
hold and elliptic filter -> the coupled platform simulation -> what the pilot feels.

The wash-out and the command chain are :mod:`hydroservo.cueing` (seed 000 §6.6-6.7); the
platform is :mod:`hydroservo.platform.dynamics`.  This module only connects them, so the
CLI (``hydroservo platform cue``), the acceptance tests (OMCT, latency) and the
benchmark (``platform-turbulence``) run one path.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from hydroservo.cueing import AircraftMotion, CueingConfig, DriveCommand, command_from_cue, cue, cueing_config, manoeuvre
from hydroservo.cueing import read_flight_csv, stroke_check
from hydroservo.cueing.washout import CueResult
from hydroservo.errors import InputError
from hydroservo.platform.dynamics import PlatformModel, PlatformResult, run_platform
from hydroservo.platform.geometry import Platform


def platform_cueing(platform: Platform) -> CueingConfig:
    """The platform file's ``[cueing]`` section, or the documented defaults."""
    spec = getattr(platform.spec, "cueing", None)
    return spec if spec is not None else cueing_config()


def aircraft_motion(name: str | None = None, csv: str | None = None, duration: float = 10.0, rate: float = 200.0,
                    **params) -> AircraftMotion:
    """A built-in manoeuvre (cueing.MANOEUVRES) or a flight CSV (cueing.read_flight_csv)."""
    if (name is None) == (csv is None):
        raise InputError("--manoeuvre / --input", None, "give exactly one: a built-in manoeuvre or a flight CSV")
    return read_flight_csv(csv) if csv is not None else manoeuvre(name, duration=duration, rate=rate, **params)


@dataclass
class CueRun:
    motion: AircraftMotion
    cue: CueResult
    drive: DriveCommand
    result: PlatformResult | None = None
    felt_specific_force: np.ndarray | None = None   # at the pilot, from the simulated platform
    felt_angular_rate: np.ndarray | None = None
    notes: list[str] = field(default_factory=list)

    def metrics(self) -> dict:
        m = {"cue": self.cue.metrics(), "drive_latency": self.drive.latency,
             "quantisation_error_max": float(np.max(self.drive.quantisation_error)),
             "saturated_frames": int(np.sum(self.drive.saturated))}
        if self.result is not None:
            t = self.result.t[:self.result.n_valid]
            tgt = np.column_stack([np.interp(t, self.cue.t, self.cue.target_specific_force[:, k]) for k in range(3)])
            err = self.felt_specific_force - tgt
            m["simulated"] = {
                "rms_specific_force_error": [float(np.sqrt(np.mean(err[:, k] ** 2))) for k in range(3)],
                "peak_leg_force": float(np.max(self.result.leg("force"))),
                "min_leg_force": float(np.min(self.result.leg("force"))),
                "max_pose_error_translation": float(np.max(np.abs(self.result.pose()[:, :3] - self.result.pose_command()[:, :3]))),
                "max_pose_error_rotation": float(np.max(np.abs(self.result.pose()[:, 3:] - self.result.pose_command()[:, 3:]))),
                "steps": self.result.stats["steps"], "wall_time": self.result.stats["wall_time"],
                "realtime_factor": float(t[-1] / self.result.stats["wall_time"]),
            }
        return m


def drive_command(platform: Platform, motion: AircraftMotion, config: CueingConfig | None = None,
                  rate: float = 200.0) -> tuple[CueResult, DriveCommand]:
    """Wash-out and command chain of an aircraft motion, sampled at ``rate`` for the simulator
    (which interpolates pose and rate by cubic Hermite between the samples)."""
    cfg = config or platform_cueing(platform)
    cr = cue(cfg, motion, pilot_position=platform.pilot)
    t_out = np.arange(motion.t[0], motion.t[-1] + 0.5 / rate, 1.0 / rate)
    dc = command_from_cue(cr, cfg, t_out)
    return cr, dc


def run_cue(platform: Platform, motion: AircraftMotion, *, simulate: bool = True, rtol: float = 1e-6,
            model: PlatformModel | None = None, config: CueingConfig | None = None, output_rate: float = 200.0) -> CueRun:
    """Cue an aircraft motion and (optionally) fly it on the coupled platform simulation."""
    cr, dc = drive_command(platform, motion, config)
    run = CueRun(motion, cr, dc)
    if not simulate:
        return run
    m = (model or PlatformModel.from_platform(platform)).copy()
    m.table(dc.t, dc.pose, dc.rate, dc.accel)
    y0 = m.equilibrium()
    t_end = float(dc.t[-1])
    t = np.linspace(0.0, t_end, int(round(t_end * output_rate)) + 1)
    r = run_platform(m, y0, t_end, t, rtol=rtol, scenario=f"cue:{motion.name}")
    run.result = r
    pilot = platform.pilot if platform.pilot is not None else np.zeros(3)
    run.felt_specific_force, run.felt_angular_rate = r.point_kinematics(pilot)
    return run


def check_stroke(platform: Platform, config: CueingConfig | None = None) -> list:
    """The §6.6 cue-duration / stroke check of the wash-out parameters for this platform."""
    return stroke_check(config or platform_cueing(platform), platform)


__all__ = ["CueRun", "aircraft_motion", "check_stroke", "drive_command", "platform_cueing", "run_cue"]
