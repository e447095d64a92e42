"""The paper's numbers and Table 1: configuration, the paper's own values, the measured table.

:class:`PaperConfig` says what :func:`vcsampler.paper.reproduce` computes; :data:`PAPER_TABLE1` holds
the paper's Table 1, typed in for comparison only; :func:`table1` measures it (relative radius of
best candidate, void-and-cluster thresholding and binned best candidate).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from ..points import DEFAULT_CANDIDATES, bin_points, threshold, white_noise
from ..points import analysis as A

#: point counts of Table 1 / Figure 1 on the paper's 512 x 512 grid (0.5 %, ... 20 %; 1,035 ~ 0.4 %)
PAPER_COUNTS = (1035, 4096, 13108, 26215, 52429)
PAPER_SIZE = 512
#: the paper's Table 1 (relative radius), typed in from the paper for comparison only ("075" = 0.75)
PAPER_TABLE1 = {
    "BC": (0.72, 0.73, 0.74, 0.74, 0.75),
    "VC": (0.64, 0.65, 0.58, 0.42, 0.42),
    "binned BC": (0.68, 0.63, 0.58, 0.41, 0.41),
}
FIG2_SIGMAS = (0.75, 1.5, 3.0, 6.0, 12.0, 24.0)


@dataclass(frozen=True)
class PaperConfig:
    """What :func:`reproduce` computes.  ``PaperConfig.quick()`` is the ``--quick`` variant."""

    size: int = PAPER_SIZE                 # mask side (the paper: 512)
    instances: int = 10                    # Table 1 / Figure 1 instances (masks, BC runs)
    sigma: float = 1.5                     # filter of Table 1 / Figure 1
    initial_density: float = 0.1           # of the masks' initial pattern (the paper: 0.2)
    candidates: float = DEFAULT_CANDIDATES  # best-candidate factor m: ceil(m k) candidates
    sigmas: tuple = FIG2_SIGMAS            # Figure 2
    fig2_instances: int = 3                # masks per sigma averaged in Figure 2's RAPS
    crop: int | None = None                # side of the dot-pattern crops (196 at 512)
    exact_max_count: int = 13108           # exact continuous BC spectra up to this count (at 512^2)
    exact_instances: int = 4
    jobs: int = 1                          # processes generating best-candidate sets
    quick_mode: bool = False

    @classmethod
    def quick(cls, **kw) -> PaperConfig:
        base = dict(instances=2, fig2_instances=1, exact_max_count=1035, exact_instances=1, quick_mode=True)
        base.update(kw)
        return cls(**base)

    def counts(self) -> tuple[int, ...]:
        """The paper's counts scaled to this mask size (same densities)."""
        if self.size == PAPER_SIZE:
            return PAPER_COUNTS
        scale = (self.size / PAPER_SIZE) ** 2
        return tuple(max(2, int(round(c * scale))) for c in PAPER_COUNTS)

    def check(self) -> PaperConfig:
        if not isinstance(self.size, int) or self.size < 16:
            raise ValueError(f"size must be an integer >= 16, got {self.size!r}")
        if not isinstance(self.instances, int) or self.instances < 1:
            raise ValueError(f"instances must be an integer >= 1, got {self.instances!r}")
        if not isinstance(self.jobs, int) or self.jobs < 1:
            raise ValueError(f"jobs must be an integer >= 1, got {self.jobs!r}")
        if not isinstance(self.fig2_instances, int) or self.fig2_instances < 1:
            raise ValueError(f"fig2_instances must be an integer >= 1, got {self.fig2_instances!r}")
        if not 0 < self.initial_density < 0.5:
            raise ValueError(f"initial_density must be in (0, 0.5), got {self.initial_density!r}")
        if not (math.isfinite(self.candidates) and self.candidates >= 0):
            raise ValueError(f"candidates must be a finite number >= 0, got {self.candidates!r}")
        if self.crop is None:
            return replace(self, crop=max(8, int(round(196 * self.size / PAPER_SIZE))))
        if not 8 <= self.crop <= self.size:
            raise ValueError(f"crop must be in [8, size], got {self.crop!r}")
        return self


def balzer_density(size: int) -> np.ndarray:
    """``rho = exp(-20 x^2 - 20 y^2) + 0.2 sin^2(pi x) sin^2(pi y)`` sampled at pixel centres on
    [-1, 1]^2 (Section 6, from Balzer et al. 2009); row index = y."""
    t = (np.arange(size) + 0.5) / size * 2.0 - 1.0
    y, x = np.meshgrid(t, t, indexing="ij")
    return np.exp(-20 * x * x - 20 * y * y) + 0.2 * np.sin(np.pi * x) ** 2 * np.sin(np.pi * y) ** 2


def _grid_min_distance2(points: np.ndarray, size: int) -> int:
    """Squared minimum toroidal distance, in pixels^2 (an integer), of points on the size grid."""
    from scipy.spatial import cKDTree
    cells = np.rint(points * size) % size
    d, _ = cKDTree(cells, boxsize=float(size)).query(cells, k=2)
    return int(round(d[:, 1].min() ** 2))


@dataclass
class Table1:
    counts: tuple
    size: int
    rho: dict = field(default_factory=dict)        # method -> (instances, counts) array, min-NN rho
    rho_mean: dict = field(default_factory=dict)   # method -> same, mean-NN rho
    grid_d2: dict = field(default_factory=dict)    # method -> (instances, counts) squared px distance


def table1(cfg: PaperConfig, masks, bcs) -> Table1:
    counts = cfg.counts()
    t = Table1(counts, cfg.size)
    for name in ("BC", "VC", "binned BC", "white noise"):
        t.rho[name] = np.zeros((cfg.instances, len(counts)))
        t.rho_mean[name] = np.zeros((cfg.instances, len(counts)))
    t.grid_d2 = {"VC": np.zeros((cfg.instances, len(counts)), int),
                 "binned BC": np.zeros((cfg.instances, len(counts)), int)}
    for s in range(cfg.instances):
        for j, c in enumerate(counts):
            sets = {"BC": bcs[s][:c], "VC": threshold(masks[s], c), "binned BC": bin_points(bcs[s][:c], cfg.size),
                    "white noise": white_noise(c, s)}
            for name, p in sets.items():
                t.rho[name][s, j] = A.relative_radius(p)
                t.rho_mean[name][s, j] = A.relative_radius(p, kind="mean")
                if name in t.grid_d2:
                    t.grid_d2[name][s, j] = _grid_min_distance2(p, cfg.size)
    return t


def _spectra(point_sets, size: int, grid: int | None):
    P = A.periodogram(point_sets, size, grid=grid)
    f, mean, var, count = A.radial_stats(P)
    with np.errstate(divide="ignore", invalid="ignore"):
        aniso = 10 * np.log10(var / mean ** 2)
    return f, mean, aniso, count
