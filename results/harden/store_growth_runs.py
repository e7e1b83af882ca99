"""Bytes per robot-hour of the log on SQLite and PostgreSQL, 10 and 30 simulated minutes.

Runs :func:`babbler.bench.store_growth.measure_growth` (what ``babbler bench store --growth``
runs) on a new SQLite file and on a new database of a throwaway PostgreSQL server
(:mod:`babbler.store.scratch_postgres`, fsync on, as a served database has it), and writes the
figures to ``results/harden/store_growth.json``.
Run: ``OPENBLAS_NUM_THREADS=1 PYTHONPATH=backend python results/harden/store_growth_runs.py``.
"""

from __future__ import annotations

import json
import tempfile
from pathlib import Path

from babbler.bench.store_growth import measure_growth
from babbler.store.scratch_postgres import PostgresServer

MINUTES = (10.0, 30.0)
OUT = Path(__file__).with_name("store_growth.json")


def main() -> None:
    runs = []
    with tempfile.TemporaryDirectory() as scratch:
        for minutes in MINUTES:
            runs.append(measure_growth(f"sqlite:///{Path(scratch) / f'growth{minutes:g}.sqlite3'}", minutes))
            print(json.dumps(runs[-1]))
    server = PostgresServer(durable=True).start()
    try:
        for minutes in MINUTES:
            runs.append(measure_growth(server.new_database(), minutes))
            print(json.dumps(runs[-1]))
    finally:
        server.stop()
    OUT.write_text(json.dumps(runs, indent=1) + "\n")


if __name__ == "__main__":
    main()
