"""Reproduce the paper's Table 1 and Figures 1-5: ``python eval/paper.py -o DIR [--quick]``.

A thin wrapper of ``vcsampler paper`` (see vcsampler/paper.py and docs/pointsets.md)."""
import sys

from vcsampler.cli import main

if __name__ == "__main__":
    sys.exit(main(["paper", *sys.argv[1:]]))
