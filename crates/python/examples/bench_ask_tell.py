"""The learner's own cost per ask/tell step from Python, with a world that costs nothing: every
answer is a precomputed image of the toy world in pixels (crates/python/tests/toy_world.py), so
the time is the call, the conversions and the learning step.

    pip install ./crates/python            # a release build, as a user's pip install is
    python crates/python/examples/bench_ask_tell.py [--trials 20000]

Prints the median over 5 repeats of the time per call of ask and tell (each trial: one ask and
two tells, the gross and the fine move), after 2000 warm-up trials.
"""

import argparse
import sys
import time
from pathlib import Path

import numpy as np

import visuomotor_som as vs

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from toy_world import ToyWorld  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=20000)
    args = ap.parse_args()
    world = ToyWorld(seed=0)
    learner = vs.Learner.for_world(world, seed=0, trials=args.trials + 2000)
    learner.train(world, 2000)
    # Answers that cost nothing: the images of real targets and of real postures, precomputed.
    targets = [world.target() for _ in range(512)]
    seen = [world.move(learner.reach(world, u, corrections=0)["postures"][0]) for u in targets]
    per_call = []
    for _ in range(5):
        calls = 0
        start = time.perf_counter()
        for t in range(args.trials):
            k = t % len(targets)
            posture = learner.ask(targets[k])
            calls += 1
            while posture is not None:
                posture = learner.tell(seen[k])
                calls += 1
        per_call.append((time.perf_counter() - start) / calls)
    print(f"{1e6 * np.median(per_call):.2f} us per ask/tell call ({calls} calls a repeat, "
          f"{learner.trials} trials learnt)")


if __name__ == "__main__":
    main()
