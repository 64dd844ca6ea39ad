# The sweep's time-left estimate replayed on the committed sweep (its real run
# times, in run order): after 1, 2, 5, 10 and 50 runs it must be within a
# factor of 2 of the time the rest really took. The estimate it replaced was
# 30 times too high on --quick (N = 350 scaled from the N = 0 run).
# Usage: estimate_check.py ROOT
import csv, sys
sys.path.insert(0, sys.argv[1] + "/bench")
import sweep
rows = list(csv.DictReader(open(sys.argv[1] + "/bench/results/sweep/sweep.csv")))
secs = [(r["mode"], r["builder"], int(r["n"]), (float(r["build_ms"]) + float(r["render_ms"])) / 1e3) for r in rows]
worst = 1.0
for k in (1, 2, 5, 10, 50):
    spent = {}
    for m, b, n, t in secs[:k]:
        spent.setdefault((m, b, n), []).append(t)
    est = sweep.estimate_left(spent, [(n, m, b) for m, b, n, _ in secs[k:]])
    true = sum(t for *_, t in secs[k:])
    ratio = max(est / true, true / est)
    worst = max(worst, ratio)
    print(f"after {k} runs: estimate {est:.0f} s, actual {true:.0f} s, off by {ratio:.2f}x")
sys.exit(0 if worst < 2.0 else 1)
