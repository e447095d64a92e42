"""Void-and-cluster rank masks (stochastic dither arrays): generation, metadata, files and a cache.

A rank mask orders all ``M x N`` cells of a toroidal array: thresholding it at ``T`` gives the ``T``
cells of lowest rank, a blue-noise dot profile of density ``T / (M N)`` (paper, Eqs. 2, 3 and 5), and
the profiles are nested (the stacking property, Section 3.2).  The ranks come from Ulichney's
void-and-cluster algorithm (Ulichney 1993; paper Section 3.3 and Eq. 4); the fast generator lives in
:mod:`vcsampler.void_and_cluster` and an exact, slow reference in :func:`void_and_cluster_reference`.

Files
-----
* ``.npy``: the ``uint32`` ranks, with the parameters in a ``.json`` file beside it.
* ``.exr``: one ``UINT`` channel ``rank`` with the parameters as header attributes (``vc_*``).
Every write goes to a temporary file in the target folder and is renamed into place, so a reader
never sees a half-written mask.  Loading checks that the ranks are a permutation of ``0..M*N-1`` and
raises :class:`MaskFileError` for a truncated, foreign or corrupt file.

Cache
-----
:func:`cached_mask` keys masks by (shape, sigma, seed, initial_density, algorithm version) in
``$VCSAMPLER_CACHE`` (default ``~/.cache/vcsampler``); a bad cache entry is regenerated.
"""
from __future__ import annotations

import json
import math
import numbers
import os
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

#: bump when the generator's output for given parameters changes (invalidates cached masks)
ALGORITHM_VERSION = 2


class MaskFileError(ValueError):
    """A mask file is missing parts, truncated, of another kind, or its ranks are not a permutation."""


# --------------------------------------------------------------------------------------------------
# argument checks (shared by the generator, the CLI and the samplers)

def normalize_shape(shape) -> tuple[int, int]:
    """``shape`` as ``(M, N)``: an int gives a square; both sides must be integers >= 2."""
    if isinstance(shape, (bool, np.bool_)):
        raise ValueError(f"shape must be an int >= 2 or a pair (M, N) of ints >= 2, got {shape!r}")
    if isinstance(shape, numbers.Integral):
        shape = (shape, shape)
    try:
        dims = tuple(shape)
    except TypeError:
        raise ValueError(f"shape must be an int >= 2 or a pair (M, N) of ints >= 2, got {shape!r}") from None
    if len(dims) != 2 or not all(isinstance(d, numbers.Integral) and not isinstance(d, (bool, np.bool_))
                                 for d in dims):
        raise ValueError(f"shape must be an int >= 2 or a pair (M, N) of ints >= 2, got {shape!r}")
    m, n = int(dims[0]), int(dims[1])
    if m < 2 or n < 2:
        raise ValueError(f"shape: each side must be >= 2, got {(m, n)}")
    if m * n > 2 ** 31:
        raise ValueError(f"shape: at most 2**31 cells, got {m}x{n}")
    return m, n


def check_sigma(sigma) -> float:
    try:
        s = float(sigma)
    except (TypeError, ValueError):
        raise ValueError(f"sigma must be a number > 0, got {sigma!r}") from None
    if not (s > 0 and math.isfinite(s)):
        raise ValueError(f"sigma must be a finite number > 0, got {sigma!r}")
    return s


def check_initial_density(initial_density) -> float:
    try:
        d = float(initial_density)
    except (TypeError, ValueError):
        raise ValueError(f"initial_density must be a number in (0, 0.5), got {initial_density!r}") from None
    if not (0.0 < d < 0.5):
        raise ValueError(f"initial_density must be in the open interval (0, 0.5), got {initial_density!r}")
    return d


def check_seed(seed) -> int:
    if isinstance(seed, (bool, np.bool_)) or not isinstance(seed, numbers.Integral) or seed < 0:
        raise ValueError(f"seed must be an integer >= 0, got {seed!r}")
    return int(seed)


def initial_pattern(shape, seed: int = 0, initial_density: float = 0.1) -> np.ndarray:
    """The random white-noise binary pattern phase 0 starts from: ``floor(d M N)`` ones (at least 1)."""
    m, n = normalize_shape(shape)
    d = check_initial_density(initial_density)
    seed = check_seed(seed)
    count = max(1, int(math.floor(d * m * n)))
    rng = np.random.default_rng(seed)
    cells = rng.choice(m * n, size=count, replace=False)
    pattern = np.zeros(m * n, dtype=bool)
    pattern[cells] = True
    return pattern.reshape(m, n)


def _check_initial(initial, m: int, n: int) -> np.ndarray:
    arr = np.asarray(initial)
    if arr.shape != (m, n):
        raise ValueError(f"initial must be a boolean array of shape {(m, n)}, got shape {arr.shape}")
    arr = arr.astype(bool)
    ones = int(arr.sum())
    if not 0 < ones < m * n / 2:
        raise ValueError(f"initial must have between 1 and M*N/2 - 1 ones, got {ones}")
    return arr


# --------------------------------------------------------------------------------------------------
# generation

def void_and_cluster(shape, sigma: float = 1.5, seed: int = 0, initial_density: float = 0.1, *,
                     initial=None, progress: bool = False) -> np.ndarray:
    """Rank mask of Ulichney's void-and-cluster algorithm: ``uint32`` array holding ``0..M*N-1`` once each.

    Parameters
    ----------
    shape : int or (M, N)
        Array size (the torus); each side >= 2.  Non-square is allowed.
    sigma : float
        Standard deviation (in cells) of the Gaussian filter ``exp(-r^2 / (2 sigma^2))`` of Eq. 4.
        1.5 is Ulichney's value; larger values cluster the dots (paper Section 5.1, Figure 2).
    seed : int
        Seed of the random initial pattern.
    initial_density : float in (0, 0.5)
        Density of the initial binary pattern (the paper used 0.2, Ulichney 0.1).
    initial : bool array (M, N), optional
        An explicit initial pattern instead of the random one (``seed`` and ``initial_density`` are
        then ignored).  The algorithm is shift invariant: rolling ``initial`` rolls the result.
    progress : bool
        Show a tqdm progress bar.

    See :mod:`vcsampler.void_and_cluster` for the algorithm, how the filter is evaluated and why the
    result equals the exact-energy algorithm on all but near-tied choices.
    """
    m, n = normalize_shape(shape)
    sigma = check_sigma(sigma)
    if initial is None:
        pattern = initial_pattern((m, n), seed, initial_density)
    else:
        pattern = _check_initial(initial, m, n)
    from .void_and_cluster import rank_cells
    return rank_cells(pattern, sigma, progress=progress)


def _toroidal_kernel(m: int, n: int, sigma: float) -> np.ndarray:
    """K[dy, dx] = exp(-(dy'^2 + dx'^2) / (2 sigma^2)) with minimum-image offsets (Eq. 4 on a torus)."""
    dy = np.minimum(np.arange(m), m - np.arange(m)).astype(np.float64)
    dx = np.minimum(np.arange(n), n - np.arange(n)).astype(np.float64)
    return np.exp(-(dy[:, None] ** 2 + dx[None, :] ** 2) / (2.0 * sigma * sigma))


def void_and_cluster_reference(shape, sigma: float = 1.5, seed: int = 0, initial_density: float = 0.1, *,
                               initial=None) -> np.ndarray:
    """Exact, slow void-and-cluster (for tests on small masks): every energy is a direct float64 sum.

    The energy of cell c is the sum over the *minority* cells m != c of ``exp(-r^2 / (2 sigma^2))``,
    r the toroidal (minimum-image) distance, recomputed from scratch at every step; no truncation, no
    FFT, no self term (Ulichney 1993).  Ties go to the lowest raster index.
      phase 0: swap the tightest cluster (max energy among 1s) and the largest void (min among 0s)
               until the cluster just removed is the void just found;
      phase 1: from that pattern remove tightest clusters, ranking n0-1 down to 0;
      phase 2: from that pattern add largest voids, ranking n0 up to M*N/2 - 1;
      phase 3: with the 0s now the minority, take the tightest cluster of 0s (max energy from other
               0s), ranking up to M*N - 1.
    Cost O((M N)^2) per step: use only for M*N up to ~2,000.
    """
    m, n = normalize_shape(shape)
    sigma = check_sigma(sigma)
    pattern = initial_pattern((m, n), seed, initial_density) if initial is None else _check_initial(initial, m, n)
    size = m * n
    k = _toroidal_kernel(m, n, sigma)
    yy, xx = np.divmod(np.arange(size), n)
    pair = k[(yy[:, None] - yy[None, :]) % m, (xx[:, None] - xx[None, :]) % n]
    np.fill_diagonal(pair, 0.0)  # no self term

    def energy(sources: np.ndarray) -> np.ndarray:
        return pair[sources].sum(axis=0)

    ones = pattern.ravel().copy()
    for _ in range(4 * size + 10):  # phase 0
        e = energy(ones)
        cluster = int(np.argmax(np.where(ones, e, -np.inf)))
        ones[cluster] = False
        e = energy(ones)
        void = int(np.argmin(np.where(ones, np.inf, e)))
        ones[void] = True
        if void == cluster:
            break
    start = ones.copy()
    n0 = int(start.sum())
    ranks = np.full(size, -1, dtype=np.int64)

    cur = start.copy()  # phase 1
    for r in range(n0 - 1, -1, -1):
        e = energy(cur)
        c = int(np.argmax(np.where(cur, e, -np.inf)))
        ranks[c] = r
        cur[c] = False

    cur = start.copy()  # phases 2 and 3
    for r in range(n0, size):
        if r < size // 2:
            e = energy(cur)
            c = int(np.argmin(np.where(cur, np.inf, e)))
        else:
            e = energy(~cur)
            c = int(np.argmax(np.where(cur, -np.inf, e)))
        ranks[c] = r
        cur[c] = True
    return ranks.reshape(m, n).astype(np.uint32)


def thresholds(ranks) -> np.ndarray:
    """Normalised thresholds ``(rank + 0.5) / (M N)`` in (0, 1): the array m' of Eq. 2."""
    r = np.asarray(ranks)
    return (r.astype(np.float64) + 0.5) / r.size


def is_permutation(ranks) -> bool:
    r = np.asarray(ranks).ravel()
    if r.size == 0 or not np.issubdtype(r.dtype, np.integer):
        return False
    if r.min() < 0 or r.max() >= r.size:
        return False
    return bool(np.all(np.bincount(r.astype(np.int64), minlength=r.size) == 1))


# --------------------------------------------------------------------------------------------------
# the mask object

@dataclass(frozen=True, eq=False)
class RankMask:
    """A rank mask with the parameters that made it.

    ``ranks[y, x]`` is the rank of cell (row y, column x); :meth:`thresholds` gives Eq. 2's m'.
    ``sigma``, ``seed`` and ``initial_density`` are ``None`` for masks of unknown origin.
    """

    ranks: np.ndarray
    sigma: float | None = None
    seed: int | None = None
    initial_density: float | None = None
    algorithm: str = f"void-and-cluster v{ALGORITHM_VERSION}"
    extra: dict = field(default_factory=dict)

    def __post_init__(self):
        r = np.ascontiguousarray(self.ranks, dtype=np.uint32) if np.asarray(self.ranks).dtype != np.uint32 \
            else np.ascontiguousarray(self.ranks)
        if r.ndim != 2:
            raise ValueError(f"ranks must be a 2D array, got {r.ndim} dimensions")
        r.setflags(write=False)
        object.__setattr__(self, "ranks", r)

    @classmethod
    def generate(cls, shape=128, sigma: float = 1.5, seed: int = 0, initial_density: float = 0.1,
                 progress: bool = False) -> "RankMask":
        ranks = void_and_cluster(shape, sigma, seed, initial_density, progress=progress)
        return cls(ranks, check_sigma(sigma), check_seed(seed), check_initial_density(initial_density))

    @property
    def shape(self) -> tuple[int, int]:
        return tuple(self.ranks.shape)

    @property
    def size(self) -> int:
        return int(self.ranks.size)

    def thresholds(self) -> np.ndarray:
        return thresholds(self.ranks)

    def dot_profile(self, count: int) -> np.ndarray:
        """Boolean image of the ``count`` lowest ranks (Eq. 5 with T = count)."""
        if not 0 <= count <= self.size:
            raise ValueError(f"count must be in [0, {self.size}], got {count}")
        return self.ranks < count

    def metadata(self) -> dict:
        return {"format": "vcsampler-rank-mask", "shape": list(self.shape), "sigma": self.sigma,
                "seed": self.seed, "initial_density": self.initial_density, "algorithm": self.algorithm,
                **({"extra": self.extra} if self.extra else {})}

    def save(self, path) -> Path:
        return save_mask(self, path)

    @classmethod
    def load(cls, path) -> "RankMask":
        return load_mask(path)

    def __repr__(self):
        m, n = self.shape
        return (f"RankMask({m}x{n}, sigma={self.sigma}, seed={self.seed}, "
                f"initial_density={self.initial_density})")


# --------------------------------------------------------------------------------------------------
# files

def _atomic_write(path: Path, write) -> None:
    """Call ``write(tmp_path)`` for a temporary file beside ``path``, then rename it into place."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp" + path.suffix, dir=path.parent)
    os.close(fd)
    try:
        write(tmp)
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise


def save_mask(mask, path) -> Path:
    """Write a :class:`RankMask` (or a bare ranks array) as ``.npy`` (+ ``.json``) or ``.exr``, atomically."""
    if not isinstance(mask, RankMask):
        mask = RankMask(np.asarray(mask))
    if not is_permutation(mask.ranks):
        raise ValueError("mask: ranks must be a permutation of 0..M*N-1")
    path = Path(path)
    suffix = path.suffix.lower()
    meta = mask.metadata()
    if suffix == ".npy":
        def write_npy(tmp):
            with open(tmp, "wb") as f:
                np.save(f, mask.ranks)
        _atomic_write(path, write_npy)
        _atomic_write(path.with_suffix(".json"), lambda tmp: Path(tmp).write_text(json.dumps(meta, indent=1)))
    elif suffix == ".exr":
        import OpenEXR

        def write_exr(tmp):
            header = {"compression": OpenEXR.ZIP_COMPRESSION, "type": OpenEXR.scanlineimage,
                      "vc_format": "vcsampler-rank-mask", "vc_json": json.dumps(meta)}
            with OpenEXR.File(header, {"rank": np.ascontiguousarray(mask.ranks, dtype=np.uint32)}) as f:
                f.write(str(tmp))
        _atomic_write(path, write_exr)
    else:
        raise ValueError(f"mask path must end in .npy or .exr, got {path.name!r}")
    return path


def load_mask(path) -> RankMask:
    """Read a mask written by :func:`save_mask`; raise :class:`MaskFileError` for a bad file."""
    path = Path(path)
    if not path.exists():
        raise FileNotFoundError(f"mask file {str(path)!r} does not exist")
    suffix = path.suffix.lower()
    meta: dict = {}
    if suffix == ".npy":
        try:
            ranks = np.load(path, allow_pickle=False)
        except Exception as exc:
            raise MaskFileError(f"mask file {str(path)!r} is not a readable .npy array ({exc})") from None
        side = path.with_suffix(".json")
        if side.exists():
            try:
                meta = json.loads(side.read_text())
            except Exception:
                raise MaskFileError(f"mask metadata {str(side)!r} is not valid JSON") from None
    elif suffix == ".exr":
        import OpenEXR
        try:
            with OpenEXR.File(str(path)) as f:
                header = f.header()
                channels = f.channels()
                if "rank" not in channels:
                    raise MaskFileError(f"{str(path)!r} has no 'rank' channel: not a vcsampler mask "
                                        f"(channels: {', '.join(channels)})")
                ranks = np.array(channels["rank"].pixels)
                meta = json.loads(header.get("vc_json", "{}"))
        except MaskFileError:
            raise
        except Exception as exc:
            raise MaskFileError(f"mask file {str(path)!r} is not a readable OpenEXR file ({exc})") from None
    else:
        raise ValueError(f"mask path must end in .npy or .exr, got {path.name!r}")
    if ranks.ndim != 2 or not np.issubdtype(ranks.dtype, np.integer):
        raise MaskFileError(f"mask file {str(path)!r} does not hold a 2D integer array "
                            f"(dtype {ranks.dtype}, shape {ranks.shape})")
    if not is_permutation(ranks):
        raise MaskFileError(f"mask file {str(path)!r} is corrupt: its ranks are not a permutation of 0..M*N-1")
    if meta.get("shape") and tuple(meta["shape"]) != ranks.shape:
        raise MaskFileError(f"mask file {str(path)!r}: header says shape {meta['shape']}, data is {ranks.shape}")
    return RankMask(ranks.astype(np.uint32), meta.get("sigma"), meta.get("seed"), meta.get("initial_density"),
                    meta.get("algorithm", "unknown"), meta.get("extra", {}))


# --------------------------------------------------------------------------------------------------
# cache

def cache_dir() -> Path:
    """Folder of cached masks: ``$VCSAMPLER_CACHE`` or ``~/.cache/vcsampler``."""
    return Path(os.environ.get("VCSAMPLER_CACHE") or Path.home() / ".cache" / "vcsampler")


def cache_path(shape, sigma: float = 1.5, seed: int = 0, initial_density: float = 0.1) -> Path:
    m, n = normalize_shape(shape)
    s, d, sd = check_sigma(sigma), check_initial_density(initial_density), check_seed(seed)
    return cache_dir() / f"vc{ALGORITHM_VERSION}_{m}x{n}_sigma{s!r}_seed{sd}_d{d!r}.npy"


def cached_mask(shape=128, sigma: float = 1.5, seed: int = 0, initial_density: float = 0.1, *,
                progress: bool = False) -> RankMask:
    """The mask for these parameters from the on-disk cache, generated (and stored) on first use.

    A cache entry that cannot be read, is not a permutation or carries other parameters is
    regenerated, never returned.
    """
    path = cache_path(shape, sigma, seed, initial_density)
    m, n = normalize_shape(shape)
    want = (check_sigma(sigma), check_seed(seed), check_initial_density(initial_density))
    if path.exists():
        try:
            mask = load_mask(path)
            if mask.shape == (m, n) and (mask.sigma, mask.seed, mask.initial_density) == want:
                return mask
        except (MaskFileError, OSError):
            pass
    mask = RankMask.generate((m, n), *want, progress=progress)
    try:
        save_mask(mask, path)
    except OSError:  # a read-only cache is not an error
        pass
    return mask
