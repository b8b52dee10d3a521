"""Where an evolution's time goes: walks of random genomes, the physics engine's share.

    .venv/bin/python benchmarks/bench_evaluation.py [--experiment FILE] [--genomes 8] [--seed 7]

Evaluates ``--genomes`` uniformly random genomes of the experiment's first stage (each
evaluation walks under the experiment's K conditions, as ``cnnum evolve`` does), in one
process, and reports the seconds a walk takes and the part of it spent inside PyBullet's
``stepSimulation`` (timed around each call, not profiled). The reference in the same run is
the bundled controller's own walk (``sim/evolved_ideal_v2.yaml``). Random genomes flail, and
their legs' contacts cost the engine more than a gait does: this is what an evolution's
first generations pay.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np
import pybullet

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from cnnum import data  # noqa: E402
from cnnum.evolve.evaluation import evaluate  # noqa: E402
from cnnum.evolve.experiment import load_experiment  # noqa: E402
from cnnum.robot import load_controller_file, run_episode  # noqa: E402

_spent = [0.0]
_step = pybullet.stepSimulation


def _timed_step(*args, **kwargs):
    t0 = time.perf_counter()
    try:
        return _step(*args, **kwargs)
    finally:
        _spent[0] += time.perf_counter() - t0


def timed(fn):
    """(wall seconds, seconds inside stepSimulation) of fn()."""
    _spent[0] = 0.0
    t0 = time.perf_counter()
    fn()
    return time.perf_counter() - t0, _spent[0]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--experiment", default=str(data.path("sim", "experiments",
                                                           "paper_v2.yaml")))
    ap.add_argument("--genomes", type=int, default=8)
    ap.add_argument("--seed", type=int, default=7)
    args = ap.parse_args(argv)
    pybullet.stepSimulation = _timed_step       # the world module calls it through pybullet
    exp = load_experiment(args.experiment)
    stage = exp.stages[0]
    settings = exp.eval_settings(exp.controller, stage.evolve)
    rng = np.random.default_rng(args.seed)
    genomes = [rng.uniform(exp.ga.gene_low, exp.ga.gene_high, 19) for _ in range(args.genomes)]
    bundled = load_controller_file(data.path("sim", "evolved_ideal_v2.yaml"))
    evaluate(genomes[0], settings, exp.seed)                         # warm-up (compiles)
    walks, wall, inside = 0, 0.0, 0.0
    for g in genomes:
        out = {}
        w, s = timed(lambda g=g, out=out: out.update(evaluate(g, settings, exp.seed)))
        walks += len(out["walks"])
        wall += w
        inside += s
    ref_wall, ref_inside = timed(lambda: run_episode(bundled.controller, bundled.simulation,
                                                     bundled.seed))
    print(f"{args.genomes} random genomes of {Path(args.experiment).name} stage 1 "
          f"({stage.evolve}), {walks} walks: {wall / walks:.3f} s a walk, "
          f"{100 * inside / wall:.0f} % of it inside stepSimulation")
    print(f"the bundled controller's walk: {ref_wall:.3f} s, "
          f"{100 * ref_inside / ref_wall:.0f} % inside stepSimulation; random walks cost "
          f"{wall / walks / ref_wall:.2f}x it")
    return 0


if __name__ == "__main__":
    sys.exit(main())
