"""Campaigns: many closed-loop runs on every core or a cluster, judged by KPIs from the plant's truth.

    python -m hil campaign SPEC.toml --out DIR [--workers N] [--engine local|dask] [--scheduler tcp://HOST:PORT]
                                     [--resume]

spec.py reads a spec and expands it into cases (hashed settings); task.py runs one case in one mode in a worker;
engine.py is where the runs run (this process, a local pool, Dask); results.py journals each finished run and
writes the tables; summary.py what the campaign found; run.py puts them together.
"""
