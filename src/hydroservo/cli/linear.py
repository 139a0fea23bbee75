"""``hydroservo linearize``, ``bode`` and ``natural-frequency``: the channel linearised at rest
(poles, modes, bandwidths, margins), its frequency response and its natural frequency versus stroke."""

from __future__ import annotations

from enum import Enum
from pathlib import Path
from typing import Annotated, Optional

import typer
from rich.table import Table

from hydroservo.cli.common import DesignArg, err, handles_errors, out, print_json, titled_table
from hydroservo.cli.paths import figure_option


class Valve(str, Enum):
    open = "open"
    closed = "closed"


class Loop(str, Enum):
    open = "open"
    closed = "closed"


@handles_errors
def linearize(
    design: DesignArg,
    position: Annotated[Optional[str], typer.Option("--position", help="piston position, e.g. '26 in' (default mid-stroke)")] = None,
    valve: Annotated[Valve, typer.Option("--valve", help="closed: blocked ports; open: with the spool dynamics")] = Valve.open,
    loop: Annotated[Loop, typer.Option("--loop", help="closed: position loop on; open: current input")] = Loop.closed,
    as_json: Annotated[bool, typer.Option("--json", help="machine-readable output (SI, Hz)")] = False,
):
    """Linearise the simulator's channel at rest: poles, modes, bandwidths, margins."""
    from hydroservo import units as u
    from hydroservo.design import load_design
    from hydroservo.linear import linearize as lin
    from hydroservo.linear.linearize import bandwidths, margins, stability, step_metrics

    d = load_design(design)
    x0 = u.parse(position, "m", "--position") if position else None
    lm = lin(d, x0, valve=valve.value, loop=loop.value)
    steps = step_metrics(lm) if loop.value == "closed" and valve.value == "open" else {}
    bw = bandwidths(lm) if not (valve.value == "closed") else {"bandwidth_3db": None, "bandwidth_90deg": None}
    if loop.value == "closed" and valve.value == "open":
        # the drive circuit's full command (position, velocity and acceleration demand together)
        bwa = bandwidths(lm, "trajectory", "acceleration")
        bw |= {"acceleration_bandwidth_3db": bwa["bandwidth_3db"], "acceleration_bandwidth_90deg": bwa["bandwidth_90deg"]}
    mg = margins(d, x0) if loop.value == "closed" and valve.value == "open" else {"gain_margin_db": None, "phase_margin_deg": None}
    st = stability(lm)
    data = {"operating_point": lm.operating_point, "states": lm.states, "stable": st["stable"],
            "unstable_poles": st["unstable_poles"], "max_real_part": st["max_real_part"],
            "poles": [[float(p.real), float(p.imag)] for p in lm.poles()],
            "modes": [{"frequency": m["frequency"], "damping": m["damping"]} for m in lm.modes()],
            **bw, "gain_margin_db": mg.get("gain_margin_db"), "phase_margin_deg": mg.get("phase_margin_deg"),
            "min_phase_margin_deg": mg.get("min_phase_margin_deg"), "gain_crossover_hz": mg.get("gain_crossover_hz"),
            "step": steps}
    if as_json:
        print_json(data)
        return
    t = Table(title=f"{d.title}: linearised at {u.format_quantity(lm.operating_point['position'], 'm')}, valve {valve.value}, loop {loop.value}",
              title_justify="left")
    t.add_column("mode")
    t.add_column("frequency", justify="right")
    t.add_column("damping", justify="right")
    for i, m in enumerate(lm.modes()):
        t.add_row(str(i + 1), f"{m['frequency']:.4g} Hz", f"{m['damping']:.3g}")
    out.print(t)
    for k, what in (("bandwidth_3db", "position loop alone (position command only)"),
                    ("bandwidth_90deg", "position loop alone (position command only)"),
                    ("acceleration_bandwidth_3db", "acceleration over acceleration command (full drive command)"),
                    ("acceleration_bandwidth_90deg", "acceleration over acceleration command (full drive command)")):
        if data.get(k) is not None:
            out.print(f"{k}: {data[k]:.4g} Hz, {what}")
    for k in ("gain_margin_db", "phase_margin_deg", "min_phase_margin_deg", "gain_crossover_hz"):
        if data.get(k) is not None:
            out.print(f"{k}: {data[k]:.4g}")
    for k, v in steps.items():
        if v is not None:
            out.print(f"step {k}: {v:.4g}{'' if k == 'overshoot' else ' s'}")
    if not st["stable"]:
        mr = st["max_real_part"]
        err.print(f"[yellow]warning:[/] the linear model is unstable: {st['unstable_poles']} pole(s) in the right "
                  f"half-plane{f' (largest real part {mr:.4g} 1/s)' if mr is not None else ''}; no bandwidth, "
                  "margin or step metric is reported", highlight=False)
    ign = {k: v for k, v in lm.operating_point.items() if k.endswith("_ignored") and v}
    if ign:
        out.print(f"[dim]not in the linear model (non-smooth at rest): {', '.join(ign)}[/]")


class BodeInput(str, Enum):
    command = "command"
    trajectory = "trajectory"
    force = "force"


class BodeOutput(str, Enum):
    position = "position"
    velocity = "velocity"
    acceleration = "acceleration"


@handles_errors
def bode(
    design: DesignArg,
    input: Annotated[BodeInput, typer.Option("--input", help="command: a position command alone; trajectory: position, "
                                                               "velocity and acceleration demand together as the wash-out "
                                                               "sends them (output over the same derivative of the command: "
                                                               "acceleration over acceleration); force: external force")] = BodeInput.command,
    output: Annotated[BodeOutput, typer.Option("--output")] = BodeOutput.position,
    position: Annotated[Optional[str], typer.Option("--position")] = None,
    velocity_feedforward: Annotated[Optional[float], typer.Option("--velocity-feedforward", help="K3 in place of the design's "
                                                                  "control.velocity_feedforward (0: the seed's Fig. 6.10 notch)")] = None,
    command_filter: Annotated[Optional[str], typer.Option("--command-filter", help="cut-off of the elliptic command "
                                                          "filter in place of the design's control.command_filter_cutoff "
                                                          "(the seed's 10 Hz: Figs. 7.10-7.11)")] = None,
    f_min: Annotated[str, typer.Option("--f-min")] = "0.05 Hz",
    f_max: Annotated[str, typer.Option("--f-max")] = "100 Hz",
    simulated: Annotated[bool, typer.Option("--simulated", help="also stepped sines of the nonlinear channel")] = False,
    amplitude: Annotated[Optional[list[str]], typer.Option("--amplitude", help="sine amplitude for --simulated (repeatable: one sweep per amplitude)")] = None,
    plot: Annotated[Optional[Path], typer.Option("--plot", callback=figure_option, help="write the Bode diagram (.png/.svg)")] = None,
    as_json: Annotated[bool, typer.Option("--json")] = False,
):
    """Bode diagram of the closed position loop (linearised; optionally simulated)."""
    import numpy as np

    from hydroservo import units as u
    from hydroservo.design import load_design
    from hydroservo.linear import linearize as lin
    from hydroservo.linear.linearize import bandwidths, flatness_db

    d = load_design(design)
    if velocity_feedforward is not None:
        if not velocity_feedforward >= 0:
            from hydroservo.errors import InputError

            raise InputError("--velocity-feedforward", velocity_feedforward, "must be a number >= 0 (1 = full feed-forward)")
        d = d.model_copy(update={"control": d.control.model_copy(update={"velocity_feedforward": velocity_feedforward})})
    if command_filter is not None:
        fc = u.parse(command_filter, "Hz", "--command-filter")
        if not fc > 0:
            from hydroservo.errors import InputError

            raise InputError("--command-filter", command_filter, "must be a positive frequency")
        d = d.model_copy(update={"control": d.control.model_copy(update={"command_filter_cutoff": fc})})
    x0 = u.parse(position, "m", "--position") if position else None
    f0, f1 = u.parse(f_min, "Hz", "--f-min"), u.parse(f_max, "Hz", "--f-max")
    if not 0 < f0 < f1:
        from hydroservo.errors import InputError

        raise InputError("--f-min", f_min, f"must be positive and below --f-max = {f_max}")
    lm = lin(d, x0)
    f = np.logspace(np.log10(f0), np.log10(f1), 200)
    h = lm.frequency_response(f, input.value, output.value)
    res = {"input": input.value, "output": output.value, "frequency": f.tolist(),
           "gain_db": (20 * np.log10(np.abs(h))).tolist(), "phase_deg": np.degrees(np.unwrap(np.angle(h))).tolist(),
           "real": h.real.tolist(), "imag": h.imag.tolist()}  # the Nyquist locus
    if input.value == "command" and output.value == "position":
        res |= bandwidths(lm)
    if input.value == "trajectory":
        res["flatness_db_to_10hz"] = flatness_db(f, h)
    if simulated:
        if input.value != "trajectory":
            from hydroservo.errors import InputError

            raise InputError("--simulated", input.value, "simulated sweeps drive the channel with a sine trajectory "
                             "(position, velocity and acceleration demand together): give --input trajectory")
        from rich.progress import Progress

        from hydroservo.linear.describing import simulated_response

        fs = np.logspace(np.log10(f0), np.log10(min(f1, 40.0)), 10)
        amps = [u.parse(a, "m", "--amplitude") for a in amplitude] if amplitude else [None]
        sweeps = []
        with Progress(console=err, transient=True) as prog:
            task = prog.add_task("stepped sines", total=len(fs) * len(amps))
            for amp in amps:
                sim = simulated_response(d, fs, amp, x0, output.value, progress=lambda: prog.advance(task), matched=True)
                sweeps.append({"amplitude": amp, "frequency": sim["frequency"].tolist(),
                               "gain_db": (20 * np.log10(sim["gain"])).tolist(), "phase_deg": sim["phase_deg"].tolist(),
                               "distortion": sim["distortion"].tolist()})
        res["simulated"] = sweeps[0]
        res["simulated_sweeps"] = sweeps
    if plot is not None:
        from hydroservo.linear.plots import plot_bode

        plot_bode(res, str(plot), d.title)
    if as_json:
        print_json(res)
        return
    t = titled_table(f"{d.title}: {output.value} / {input.value}", ("frequency [Hz]", "gain [dB]", "phase [deg]"))
    for k in range(0, len(f), 20):
        t.add_row(f"{f[k]:.3g}", f"{res['gain_db'][k]:.2f}", f"{res['phase_deg'][k]:.1f}")
    out.print(t)
    for k in ("bandwidth_3db", "bandwidth_90deg"):
        if res.get(k) is not None:
            out.print(f"{k}: {res[k]:.4g} Hz")
    if res.get("flatness_db_to_10hz"):
        lo, hi = res["flatness_db_to_10hz"]
        out.print(f"{output.value} over {output.value} command from {f0:.3g} to 10 Hz: {lo:+.2f} to {hi:+.2f} dB "
                  "(flat in seed 000 Figs. 6.11, 7.4-7.9)")
    if plot is not None:
        out.print(f"figure: {plot}")


@handles_errors
def natural_frequency(
    design: DesignArg,
    points: Annotated[int, typer.Option("--points", min=3, max=401)] = 41,
    plot: Annotated[Optional[Path], typer.Option("--plot", callback=figure_option)] = None,
    as_json: Annotated[bool, typer.Option("--json")] = False,
):
    """Natural frequency versus stroke, valve closed: linearised, blocked-port formula, Ulrich."""
    from hydroservo import units as u
    from hydroservo.design import load_design
    from hydroservo.linear import natural_frequency_curve

    d = load_design(design)
    c = natural_frequency_curve(d, n=points)
    res = {k: (v.tolist() if hasattr(v, "tolist") else v) for k, v in c.items()}
    if plot is not None:
        from hydroservo.linear.plots import plot_natural_frequency

        plot_natural_frequency(c, str(plot), d.title)
    if as_json:
        print_json(res)
        return
    t = titled_table(f"{d.title}: natural frequency versus stroke (valve closed)",
              ("position", "linearised [Hz]", "blocked-port formula [Hz]", "Ulrich effective [Hz]"))
    step = max(1, points // 12)
    for k in range(0, points, step):
        t.add_row(u.format_quantity(c["position"][k], "m"), f"{c['linearized'][k]:.3f}", f"{c['blocked_port'][k]:.3f}",
                  f"{c['ulrich'][k]:.3f}")
    out.print(t)
    out.print(f"minimum {c['minimum_frequency']:.3f} Hz at {u.format_quantity(c['minimum_position'], 'm')}")
    if plot is not None:
        out.print(f"figure: {plot}")
