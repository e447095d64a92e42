"""Write the shipped rotation set with every mask's values randomly permuted: a white arrangement.

Each pixel still moves the same base sets by a uniformly distributed rotation (a permutation of the
value grid, like every optimised mask), so the per-pixel error and the plain MSE are those of the
shipped set; only the screen-space arrangement is gone.  Rendering with it separates what the blue
arrangement does from what the base sets do -- after a screen-space filter, and after a denoiser
(Intel Open Image Denoise is trained on white noise):

    python eval/white_arrangement.py white.npz [--seed 12345]
    vcsampler eval --scenes cornell,room,soft_shadow,textured_light --size 64 --spp 1,2,4,8,16 --seeds 16 \\
        --samplers 'independent,zsobol,multijitter,vcsampler,vcsampler:rotation_masks=white.npz' --no-battery \\
        --no-envlights -o out/white

(the report's columns ``mse_oidn_aux`` in ``measurements.csv``: the MSE after OIDN with albedo and normals).
"""
from __future__ import annotations

import argparse
import dataclasses

import numpy as np


def white_set(seed: int = 12345):
    """The shipped :class:`~vcsampler.optimize.rotations.RotationSet` with each mask randomly permuted."""
    from vcsampler.optimize.rotations import RotationSet, default_rotations
    shipped = default_rotations()
    rng = np.random.default_rng(seed)

    def shuffled(stack):
        if stack is None:
            return None
        stack = np.asarray(stack)
        return np.stack([rng.permutation(m.ravel()).reshape(m.shape) for m in stack])

    by_count = {}
    for n in shipped.counts:
        m = shipped.get(n)
        by_count[n] = dataclasses.replace(m, values=shuffled(m.values), values_reversed=shuffled(m.values_reversed))
    return RotationSet(shipped.config, by_count)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("output", help="rotation file to write (.npz)")
    ap.add_argument("--seed", type=int, default=12345)
    args = ap.parse_args(argv)
    print(f"wrote {white_set(args.seed).save(args.output)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
