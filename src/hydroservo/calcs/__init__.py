"""Closed-form design calculations (SI floats in, SI floats out).

Each module holds small documented functions, one per physical relation, and
registers composite calculations under the names the reference-cases files use.
"""

from hydroservo.calcs.lookup import all_calcs, get, run

__all__ = ["all_calcs", "get", "run"]
