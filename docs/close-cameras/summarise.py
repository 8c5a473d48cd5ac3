"""Tables of docs/close-cameras.md from the CSV files of study.sh (standard library only).

    python3 docs/close-cameras/summarise.py OUT/a_close_*.csv [--k 1,3] [--trials 10000]

One row per (label, body, cameras, trial, k): the number of seeds, the median of the per-seed
medians, the worst seed's median, the seeds whose median is below 0.05% and 0.01% of D, the
median of the per-seed 90th percentiles, the worst target, the targets (all seeds) worse than
their gross move, worse than after one correction (k >= 2) and above 1% of D, and the median
training error over the 1000 trials before the checkpoint. Errors are % of D.

    python3 docs/close-cameras/summarise.py --rise OUT/c_*.csv

For long runs: per seed, the mean training error over the last 10 000 trials of the run over
that of trials 9000..9999 (the worst seed, and the seeds where it rose), and the test median
after three corrections at the last checkpoint over that at 10 000.
"""
import collections
import csv
import statistics
import sys


def load(files):
    rows = []
    for f in files:
        rows += list(csv.DictReader(open(f)))
    return rows


def table(rows, ks, trials):
    groups = collections.OrderedDict()
    for r in rows:
        key = (r["label"], r["body"], r["cameras"], int(r["trial"]), int(r["k"]))
        groups.setdefault(key, []).append(r)
    print("| label | body | cameras | trial | k | seeds | median | worst seed | <0.05% | <0.01% "
          "| median p90 | worst target | >gross | >k1 | >1% | train 1k |")
    print("|---" * 16 + "|")
    for (label, body, cameras, t, k), rs in groups.items():
        if (ks and k not in ks) or (trials and t not in trials):
            continue
        med = [float(r["median"]) for r in rs]
        worse_k1 = sum(int(r["worse_than_k1"]) for r in rs) if k >= 2 else "-"
        print(f"| {label} | {body} | {cameras} | {t} | {k} | {len(rs)} "
              f"| {statistics.median(med):.4f} | {max(med):.4f} "
              f"| {sum(m < 0.05 for m in med)} | {sum(m < 0.01 for m in med)} "
              f"| {statistics.median(float(r['p90']) for r in rs):.4f} "
              f"| {max(float(r['worst']) for r in rs):.3f} "
              f"| {sum(int(r['worse_than_gross']) for r in rs)} | {worse_k1} "
              f"| {sum(int(r['over_1pct']) for r in rs)} "
              f"| {statistics.median(float(r['train_1k']) for r in rs):.3f} |")


def rise(files):
    for f in files:
        rows = list(csv.DictReader(open(f)))
        last = max(int(r["trial"]) for r in rows)
        pick = lambda t, k, col: {r["seed"]: float(r[col]) for r in rows
                                  if int(r["trial"]) == t and r["k"] == k}
        early, late = pick(10000, "0", "train_1k"), pick(last, "0", "train_10k")
        t10, tl = pick(10000, "3", "median"), pick(last, "3", "median")
        ratios = [late[s] / early[s] for s in early]
        tests = [tl[s] / t10[s] for s in t10]
        print(f"{f}: training late/early worst {max(ratios):.3f}, rose on "
              f"{sum(x > 1 for x in ratios)}/{len(ratios)}; test k=3 {last}/10000 "
              f"worst {max(tests):.2f}, median {statistics.median(tests):.2f}")


def main(args):
    ks, trials, files, mode = None, None, [], "table"
    it = iter(args)
    for a in it:
        if a == "--k":
            ks = [int(x) for x in next(it).split(",")]
        elif a == "--trials":
            trials = [int(x) for x in next(it).split(",")]
        elif a == "--rise":
            mode = "rise"
        else:
            files.append(a)
    if mode == "rise":
        rise(files)
    else:
        table(load(files), ks, trials)


if __name__ == "__main__":
    main(sys.argv[1:])
