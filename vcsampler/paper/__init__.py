"""Reproducing the paper's Table 1 and Figures 1-5 (``vcsampler paper``).

* :mod:`.data` -- :class:`PaperConfig`, the paper's own Table 1, the measured Table 1.
* :mod:`.figures` -- Figures 1-5.
* :mod:`.report` -- ``report.md``.
* :mod:`.reproduction` -- :func:`reproduce`, which runs it all.
"""
from ..points import cached_best_candidate
from .data import PAPER_COUNTS, PAPER_SIZE, PAPER_TABLE1, PaperConfig, Table1, balzer_density, table1
from .reproduction import reproduce

__all__ = ["PAPER_COUNTS", "PAPER_SIZE", "PAPER_TABLE1", "PaperConfig", "Table1", "balzer_density",
           "cached_best_candidate", "reproduce", "table1"]
