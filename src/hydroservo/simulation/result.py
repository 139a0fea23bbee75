"""What every simulated run returns: the result base of a channel run
(:class:`~hydroservo.simulation.run.SimulationResult`) and of a coupled platform run
(:class:`~hydroservo.platform.dynamics.PlatformResult`).

A :class:`RunResult` holds the output times, the states and the diagnostics, how many rows
were computed, the solver's status, message and counters, the scenario's metrics, notes and
warnings, and writes its valid rows as a table.  A failed integration raises a
:class:`RunError` that keeps the partial result.  The command line prints, saves and reports
either kind of run through this base.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from hydroservo.errors import HydroservoError


class RunError(HydroservoError):
    """The integration failed; ``result`` holds everything computed up to the failure (None
    where the run could not start)."""

    def __init__(self, message: str, result: "RunResult | None"):
        super().__init__(message)
        self.result = result


def solver_stats(res, wall: float, states: int) -> dict:
    """The solver's counters of one run (a :class:`~hydroservo.simulation.solver.SolveResult`),
    its wall time in the solver and the number of integrated states."""
    return {"steps": res.n_steps, "rejected": res.n_rejected, "rhs_evaluations": res.n_rhs, "jacobians": res.n_jac,
            "events": res.n_events_total, "wall_time": wall, "states": states}


@dataclass
class RunResult:
    """Time series of one run (SI): ``t`` the output times, ``y`` the states, ``aux`` the
    diagnostics, of which the first ``n_valid`` rows were computed (the rest NaN after a
    failure); ``status`` / ``message`` the solver's, ``stats`` its counters (:func:`solver_stats`)."""

    scenario: str
    title: str
    t: np.ndarray
    y: np.ndarray
    aux: np.ndarray
    n_valid: int
    status: int
    message: str
    stats: dict
    metrics: dict = field(default_factory=dict)
    notes: list[str] = field(default_factory=list)
    #: results outside what the design or the model allows (hard-stop impacts, overloads)
    warnings: list[str] = field(default_factory=list)

    @property
    def success(self) -> bool:
        return self.status == 0

    @property
    def wall_time(self) -> float:
        """Seconds spent in the solver."""
        return float(self.stats["wall_time"])

    @property
    def simulated_time(self) -> float:
        """The last computed output time."""
        return float(self.t[self.n_valid - 1])

    def series(self) -> dict[str, np.ndarray]:
        """The table's columns after ``t``, name -> values over the valid rows."""
        raise NotImplementedError

    def column_units(self) -> dict[str, str] | None:
        """SI unit of each column of the table, or None for a table written without units."""
        return None

    def to_frame(self):
        """pandas DataFrame of the valid rows; with :meth:`column_units`, the units in
        ``df.attrs['units']`` and the scenario in ``df.attrs['scenario']``."""
        import pandas as pd

        df = pd.DataFrame({"t": self.t[:self.n_valid], **self.series()})
        units = self.column_units()
        if units is not None:
            df.attrs["units"] = units
            df.attrs["scenario"] = self.scenario
        return df

    def write(self, path: str) -> str:
        """Write the valid rows to Parquet (``.parquet``) or CSV (anything else); with units, they
        go in the Parquet metadata (with the scenario, metrics and status) and the CSV header."""
        df = self.to_frame()
        units = df.attrs.get("units")
        if str(path).endswith(".parquet"):
            if units is None:
                df.to_parquet(path, index=False)
            else:
                self._write_parquet_with_units(df, units, path)
        elif units is None:
            df.to_csv(path, index=False)
        else:
            df.rename(columns={c: f"{c} [{units.get(c, '')}]" for c in df.columns}).to_csv(path, index=False)
        return str(path)

    def _write_parquet_with_units(self, df, units: dict, path: str) -> None:
        import json

        import pyarrow as pa
        import pyarrow.parquet as pq

        table = pa.Table.from_pandas(df, preserve_index=False)
        meta = dict(table.schema.metadata or {})
        meta[b"hydroservo"] = json.dumps({"units": units, "scenario": self.scenario, "metrics": self.metrics,
                                          "status": self.status, "message": self.message}).encode()
        pq.write_table(table.replace_schema_metadata(meta), path)


__all__ = ["RunError", "RunResult", "solver_stats"]
