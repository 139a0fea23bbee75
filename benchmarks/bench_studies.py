"""Study throughput: channel simulations per second, serial vs Dask with 1 and 2 workers.

    .venv/bin/python benchmarks/bench_studies.py [--points 200] [--json]

(the same as ``hydroservo bench --case study-throughput``; the logic is in
hydroservo.bench.studies)
"""

from __future__ import annotations

import argparse
import json
import sys


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--points", type=int, default=200)
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args(argv)
    from hydroservo.bench.studies import study_throughput

    res = study_throughput(a.points)
    if a.json:
        print(json.dumps(res, indent=2))
    else:
        for k, v in res.items():
            print(f"{k}: {v:.3g}" if isinstance(v, float) else f"{k}: {v}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
