"""(Experiment record, 2026-12-24, second session.)  benchmarks.convergence's forced_reference task (A = 15 mm, 1.2 Hz,
10 s, fixed dt = 0.1 l0) at l0 = 0.005, seeds 12345 / 1: the full mode's noise column one spacing further.  Writes
/tmp/exp/noise005.json (the rows: noise-l0-0.005-2026-12-24.json)."""
import sys, json
from pathlib import Path
sys.path.insert(0, str(Path(__file__).resolve().parents[3]))   # the repository root
from benchmarks.convergence import run_tasks, source_commit
tasks = [("forced_reference", {"spacing": 0.005, "seed": s, "old": False, "t_end": 10.0}) for s in (12345, 1)]
rows = run_tasks(tasks, 2)
print(json.dumps(rows))
json.dump({"experiment": "benchmarks.convergence forced_reference at l0 = 0.005 (the full mode's task, 10 s, dt = 0.1 l0), the defaults of 2026-12-24",
           "commit": source_commit(), "date": "2026-12-24", "rows": rows}, open("/tmp/exp/noise005.json", "w"), indent=1)
