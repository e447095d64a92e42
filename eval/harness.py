"""Run the sampler evaluation harness (the same as ``vcsampler eval``).

    python eval/harness.py --quick -o out/eval-quick     # a few minutes on 2 cores
    python eval/harness.py -o out/eval                   # the full evaluation
"""
import sys

from vcsampler.cli import main

if __name__ == "__main__":
    sys.exit(main(["eval", *sys.argv[1:]]))
