"""1D dimensions: the void-and-cluster rank mask against optimised 1D masks (vcsampler.optimize).

For each sample count, a 64x64 1D mask is optimised as ``vcsampler optimize --masks-1d 1`` would
(stratified set ``(k + u) / n`` per pixel, 256 steps at stratified levels and 32 smooth waves), and
both it and the rank mask it starts from are scored on held-out integrands that every pixel shares:
256 steps ``1[x < t]`` (the discrete choices: Russian roulette, lobe and light selection) and 64 waves
``exp(a x) cos(b x + c)`` (smooth: time, wavelength, distance).  Printed: the blurred squared error
(Gaussian 1 px, 4 random toroidal offsets) of the rank mask over the optimised mask's (> 1: the
optimised mask is better).  Run: ``python eval/one_d_masks.py [--counts 1,2,4,8,16,32]``.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

SIDE = 64


def blurred(mask, n, fam, offsets=4) -> float:
    from vcsampler.harness import metrics
    from vcsampler.optimize import integrands
    from vcsampler.optimize.rotations import strata_sets
    table = integrands.error_table(strata_sets(n, SIDE), fam).astype(np.float64)
    out = []
    for sd in range(offsets):
        r = np.random.default_rng(100 + sd)
        a = np.roll(np.asarray(mask).reshape(SIDE, SIDE), tuple(r.integers(0, SIDE, 2)), (0, 1)).ravel()
        out.append(np.mean([metrics.blurred_mse(e, 1.0) for e in table[a].T.reshape(-1, SIDE, SIDE)]))
    return float(np.mean(out))


def main(argv=None) -> int:
    from vcsampler.validation import arg_int_list
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--counts", type=arg_int_list(1, 4096), default="1,2,4,8,16,32")
    args = ap.parse_args(argv)
    from vcsampler import cached_mask
    from vcsampler.optimize import integrands
    from vcsampler.optimize.rotations import TrainingConfig, _optimize_mask_1d
    rng = np.random.default_rng(77)
    held = {"steps": integrands.steps_1d(256, rng), "waves": integrands.waves_1d(64, rng)}
    cfg = TrainingConfig(masks_1d=1)
    start = np.asarray(cached_mask(SIDE, 1.5, cfg.seed + 101).ranks, dtype=np.int64).ravel()
    print("| spp | steps: rank mask / optimised | waves: rank mask / optimised |")
    print("|---|---|---|")
    for n in args.counts:
        opt, _ = _optimize_mask_1d(n, 0, cfg)
        cells = [f"{blurred(start, n, f) / blurred(opt.ravel(), n, f):.2f}" for f in held.values()]
        print(f"| {n} | " + " | ".join(cells) + " |", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
