"""Teach PyBullet's KUKA iiwa to reach what its two rendered cameras see, from pixels alone.

    pip install ./crates/python pybullet numpy matplotlib
    python crates/python/examples/pybullet_learn.py [--trials 3000] [--size 320x240] [--out DIR]

The learner (`visuomotor_som.Learner`, the robust recipe on the paper's 7 x 12 x 4 lattice)
drives `PyBulletWorld` (pybullet_world.py, beside this file) through its two methods: it shows a
target and gets back where the cameras see a green sphere; it sends joint angles and gets back
where they see a red marker on the flange. Both are found in TinyRenderer's pixels by colour; the
learner never sees a 3-D point or a model of the arm. After training, the map is tested with
learning off on held-out targets (`Learner.test`), the error measured by PyBullet's own forward
kinematics, and beside it the cameras' limit: a visual servo from the learner's own gross
posture with a finite-difference image Jacobian, through the same rendered images.

Writes DIR/results.json, DIR/learning_curve.csv and, with matplotlib, DIR/learning_curve.png
(the error in mm after the fine move vs trial, a 100-trial running median).
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

import visuomotor_som as vs
from pybullet_world import PyBulletWorld, cpu_name, servo


def running_median(x: np.ndarray, window: int) -> np.ndarray:
    out = np.full(len(x), np.nan)
    for t in range(len(x)):
        w = x[max(0, t - window + 1): t + 1]
        w = w[np.isfinite(w)]
        if len(w):
            out[t] = np.median(w)
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=3000, help="training trials")
    ap.add_argument("--size", default="320x240", help="both images' size, WIDTHxHEIGHT px")
    ap.add_argument("--targets", type=int, default=100, help="held-out test targets")
    ap.add_argument("--servo", type=int, default=None,
                    help="held-out targets for the servo limit (default: --targets; 0: none)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", type=Path, default=Path("target/pybullet"))
    args = ap.parse_args()
    width, height = (int(s) for s in args.size.split("x"))
    args.out.mkdir(parents=True, exist_ok=True)

    world = PyBulletWorld(args.seed, width, height)
    start = time.perf_counter()
    learner = vs.Learner.for_world(world, seed=args.seed, trials=args.trials)
    made = time.perf_counter() - start

    def progress(done: int, total: int) -> None:
        rate = 60 * done / (time.perf_counter() - began)
        print(f"  {done:>6} / {total} trials, {rate:.0f} a minute", flush=True)

    print(f"{learner}: made from {learner.neuron_count} target images in {made:.1f} s on "
          f"{cpu_name()}", flush=True)
    began = time.perf_counter()
    learner.train(world, args.trials, progress=progress, every=max(args.trials // 10, 1))
    trained = time.perf_counter() - began
    per_minute = 60 * args.trials / trained

    began = time.perf_counter()
    t = learner.test(world, targets=args.targets, corrections=3)
    tested = time.perf_counter() - began
    reached = 1 - (t["unseen"] + t["lost"]) / args.targets

    # The cameras' limit: from the learner's own gross posture, a servo through the same images.
    servo_targets = args.targets if args.servo is None else args.servo
    limit = []
    for i in range(servo_targets):
        u = world.target(held_out=i)
        if u is None:
            continue
        gross = learner.reach(world, u, corrections=0)["postures"][0]
        limit.append(servo(world, i, 3, start=gross))
    limit = 1e3 * np.array(limit) if limit else np.full((1, 3), np.nan)

    curve = learner.learning_curve
    results = {
        "cpu": cpu_name(),
        "size": [width, height],
        "image_scale_px": learner.image_scale,
        "trials": args.trials,
        "trials_per_minute": per_minute,
        "seconds": {"made": made, "trained": trained, "tested": tested},
        "test_targets": args.targets,
        "reached_share": reached,
        "unseen": t["unseen"],
        "lost": t["lost"],
        "median_mm": (1e3 * t["median_m"]).tolist(),
        "p90_mm": (1e3 * t["p90_m"]).tolist(),
        "image_median_px": t["image_median"].tolist(),
        "servo_limit_median_mm": np.nanmedian(limit, axis=0).tolist(),
        "training_median_mm_last_500": 1e3 * float(np.nanmedian(curve[-500:, 1])),
    }
    (args.out / "results.json").write_text(json.dumps(results, indent=2) + "\n")
    np.savetxt(args.out / "learning_curve.csv", curve, delimiter=",",
               header="image_error_px,error_m", comments="")
    print(json.dumps(results, indent=2))

    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return
    fig, ax = plt.subplots(figsize=(7, 4))
    trial = np.arange(1, len(curve) + 1)
    ax.semilogy(trial, 1e3 * curve[:, 1], ".", ms=1, color="0.7", label="each trial")
    ax.semilogy(trial, 1e3 * running_median(curve[:, 1], 100), color="C0",
                label="100-trial running median")
    ax.axhline(results["median_mm"][3], color="C1", ls="--",
               label=f"held-out, 3 corrections: {results['median_mm'][3]:.2f} mm")
    ax.axhline(results["servo_limit_median_mm"][2], color="C2", ls=":",
               label=f"servo limit, 3 steps: {results['servo_limit_median_mm'][2]:.2f} mm")
    ax.set_xlabel("trial")
    ax.set_ylabel("error after the fine move, mm (PyBullet's kinematics)")
    ax.set_title(f"KUKA iiwa in PyBullet, {width}x{height} rendered cameras")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(args.out / "learning_curve.png", dpi=120)


if __name__ == "__main__":
    main()
