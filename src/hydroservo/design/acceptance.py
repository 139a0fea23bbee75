"""Limits and settings of the acceptance suite: the ``[acceptance]`` section of a platform file.

Defaults are the seed's requirements (seed 000 §2.1) and its test conditions (§7.1);
every value can be overridden in the platform file, as quantity strings.
"""

from __future__ import annotations

from typing import Literal

from pydantic import Field

from hydroservo.design.base import Section
from hydroservo.design.quantity import q, q_list
from hydroservo.units import G_N


class AcceptanceConfig(Section):
    # seed 000 §2.1 requirements
    response_time: q("s") = Field(0.05, description="largest response time: measured acceleration to 63 % of an "
                                                    "acceleration-command step (seed 000 §2.1: 'less than .05 seconds')")
    acceleration_bandwidth: q("Hz") = Field(3.0, description="smallest frequency of the -3 dB point and of the 90 deg "
                                                             "phase lag of actual / commanded vertical acceleration (§2.1)")
    vibration_level: q("m/s**2") = Field(0.25 * G_N, description="vibration the platform must produce (§2.1: 0.25 g)")
    vibration_frequency: q("Hz") = Field(10.0, description="... up to this frequency (§2.1: 10 Hz)")
    spurious_acceleration: q("m/s**2") = Field(0.02 * G_N, description="largest spurious acceleration at the pilot "
                                                                            "with one jack driven at 10 % at 0.5 Hz (§2.1: 0.02 g)")
    spurious_drive_fraction: q("") = Field(0.10, description="amplitude of the single-jack drive, fraction of the half stroke (§2.1: 10 %)")
    spurious_drive_frequency: q("Hz") = Field(0.5, description="frequency of the single-jack drive (§2.1: 0.5 Hz)")
    latency_budget: q("s") = Field(0.150, description="largest total latency, cueing + filter + servo (§7.1: 150 ms regulation)")
    # optional limits (pass/fail only where given)
    noise_ratio_max: q("") | None = Field(None, description="largest acceleration noise ratio in the driven axis")
    hysteresis_max: q("m") | None = Field(None, description="largest hysteresis (loop width) of a slow heave sine")
    threshold_time_max: q("s") | None = Field(None, description="largest time to 63 % of a small step")
    leg_balance_max: q("") | None = Field(None, description="largest spread of leg forces over their mean in a pure-axis motion")
    min_excursion: q_list("m") | None = Field(None, description="smallest single-axis excursions x, y, z (m) ...")
    min_velocity: q_list("m/s") | None = Field(None, description="smallest velocities x, y, z (m/s)")
    min_acceleration: q_list("m/s**2") | None = Field(None, description="smallest accelerations x, y, z (m/s^2)")
    # test settings (seed 000 §7.1)
    noise_frequency: q("Hz") = Field(0.5, description="frequency of the noise and turn-around-bump runs (§7.1: 0.5 Hz)")
    noise_amplitudes: q_list("") = Field([0.05, 0.2], description="noise runs: amplitudes as fractions of each axis's excursion")
    noise_command: Literal["drive", "exact"] = Field(
        "drive", description="the noise runs' sine: 'drive' computer-generated, through the host frames, D/A steps and "
                             "command filter of [cueing.drive] (§7.1: the filter is there 'to eliminate computer "
                             "iteration noise'); 'exact' the analytic sine, without digital noise")
    df_frequencies: q_list("Hz") = Field([0.5, 1.0, 2.0, 5.0, 10.0], description="describing-function frequencies")
    df_amplitudes: q_list("") = Field([0.02, 0.1], description="describing-function amplitudes as fractions of each "
                                                              "axis's acceleration-limited amplitude at the frequency")
    bandwidth_acceleration: q("m/s**2") = Field(0.1 * G_N, description="acceleration amplitude of the heave "
                                                                            "frequency-response runs of the requirements test")
    threshold_step: q("m") = Field(0.0001, description="small heave step of the dynamic-threshold test")
    hysteresis_frequency: q("Hz") = Field(0.05, description="frequency of the very slow sine of the hysteresis test")
    hysteresis_amplitude: q("m") = Field(0.01, description="heave amplitude of the hysteresis test")
