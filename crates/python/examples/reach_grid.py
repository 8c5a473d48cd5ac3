"""Train the paper's map, reach a grid of targets over its work space, plot the error map and
the learning curve.

    pip install ./crates/python matplotlib
    python crates/python/examples/reach_grid.py [--seed 0] [--trials 10000] [--out reach_grid.png]

The left panels show the final error (after the fine move, as a percentage of the work space's
size D) over a grid of targets on three horizontal slices of the work space, seen from above;
the right panel the learning curve (error per trial, a running mean of 100 trials).
"""

import argparse
import time

import numpy as np

import visuomotor_som as vs


def running_mean(x: np.ndarray, k: int) -> np.ndarray:
    """The mean of each k consecutive values, NaN (unseen targets) left out."""
    ok = ~np.isnan(x)
    sums = np.convolve(np.where(ok, x, 0.0), np.ones(k), "valid")
    counts = np.convolve(ok.astype(float), np.ones(k), "valid")
    return sums / np.maximum(counts, 1)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--trials", type=int, default=None, help="default: the config's (10 000)")
    p.add_argument("--grid", type=int, default=25, help="targets per horizontal axis")
    p.add_argument("--out", default="reach_grid.png")
    args = p.parse_args()

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    setup = vs.Setup.paper()
    started = time.perf_counter()
    m = vs.train(
        setup,
        seed=args.seed,
        trials=args.trials,
        progress=lambda done, total: print(f"\r{done}/{total} trials", end="", flush=True),
    )
    print(f"\ntrained in {time.perf_counter() - started:.2f} s: {m}")

    (lo, hi), d = setup.work_space, setup.linear_dimension
    xs = np.linspace(lo[0], hi[0], args.grid)
    ys = np.linspace(lo[1], hi[1], args.grid)
    zs = np.linspace(lo[2], hi[2], 3)
    X, Y = np.meshgrid(xs, ys, indexing="xy")
    fig = plt.figure(figsize=(13, 4.2), layout="constrained")
    gs = fig.add_gridspec(1, 4, width_ratios=[1, 1, 1, 1.5])
    errors = []
    for k, z in enumerate(zs):
        targets = np.column_stack([X.ravel(), Y.ravel(), np.full(X.size, z)])
        r = m.reach(targets)
        errors.append(100 * r.error_d.reshape(X.shape))
    vmax = max(np.nanpercentile(e, 99) for e in errors)
    maps = []
    for k, (z, e) in enumerate(zip(zs, errors)):
        ax = fig.add_subplot(gs[0, k])
        maps.append(ax)
        im = ax.pcolormesh(X, Y, e, shading="nearest", vmin=0, vmax=vmax, cmap="viridis")
        ax.set_title(f"z = {z:.2f} m: median {np.median(e):.2f}% of D", fontsize=9)
        ax.set_xlabel("x (m)")
        if k == 0:
            ax.set_ylabel("y (m)")
        ax.set_aspect("equal")
    fig.colorbar(im, ax=maps, location="bottom", shrink=0.6, label="final error after the fine move (% of D; colours capped at the 99th percentile)")

    ax = fig.add_subplot(gs[0, 3])
    curve = m.learning_curve
    t = np.arange(100, len(curve) + 1)
    ax.semilogy(t, 100 * running_mean(curve[:, 1], 100), label="after the gross move", color="#E69F00")
    ax.semilogy(t, 100 * running_mean(curve[:, 0], 100), label="after the fine move", color="#0072B2")
    ax.axhline(100 * vs.LEVEL, color="grey", lw=0.8, ls="--", label=f"{100 * vs.LEVEL:.0f}% of D")
    ax.set_xlabel("trial")
    ax.set_ylabel("error (% of D, mean of 100 trials)")
    v = m.verdict
    verdict = "converged" if v["converged"] else "not converged"
    ax.set_title(f"seed {args.seed}: {verdict}, final error {100 * v['final_error']:.2f}% of D", fontsize=9)
    ax.legend(fontsize=8)
    ax.grid(True, which="both", lw=0.3)
    fig.suptitle(f"{setup.name}: {len(zs) * X.size} targets reached after {m.trials} trials (D = {d} m)", fontsize=10)
    fig.savefig(args.out, dpi=80)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
