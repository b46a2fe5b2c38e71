"""The run engine shared by `coto bench` and `coto dataset`: one work-unit type (unit.py),
one executor with per-worker caches (execute.py), one manifest (manifest.py) and one runner
on a local process pool or Ray (runner.py). Bench and dataset only plan units and report."""
