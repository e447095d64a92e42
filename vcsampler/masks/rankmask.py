"""The :class:`RankMask` object and its files.

Files
-----
* ``.npy``: the ``uint32`` ranks, with the parameters in a ``.json`` file beside it.
* ``.exr``: one ``UINT`` channel ``rank`` with the parameters as header attributes (``vc_*``).
Every write is atomic (:func:`vcsampler.io.atomic_write`), so a reader never sees a half-written
mask.  Loading checks that the ranks are a permutation of ``0..M*N-1`` and raises
:class:`MaskFileError` for a truncated, foreign or corrupt file.
"""
from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..io import atomic_write, write_npy, write_text
from ..validation import check_seed
from .generate import (
    ALGORITHM_VERSION,
    check_initial_density,
    check_sigma,
    is_permutation,
    thresholds,
    void_and_cluster,
)


class MaskFileError(ValueError):
    """A mask file is missing parts, truncated, of another kind, or its ranks are not a permutation."""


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
                 progress: bool = False) -> RankMask:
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
    def load(cls, path) -> RankMask:
        return load_mask(path)

    def __repr__(self):
        m, n = self.shape
        return (f"RankMask({m}x{n}, sigma={self.sigma}, seed={self.seed}, "
                f"initial_density={self.initial_density})")


# --------------------------------------------------------------------------------------------------
# files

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
        write_npy(path, mask.ranks)
        write_text(path.with_suffix(".json"), json.dumps(meta, indent=1))
    elif suffix == ".exr":
        import OpenEXR

        def write_exr(tmp):
            header = {"compression": OpenEXR.ZIP_COMPRESSION, "type": OpenEXR.scanlineimage,
                      "vc_format": "vcsampler-rank-mask", "vc_json": json.dumps(meta)}
            with OpenEXR.File(header, {"rank": np.ascontiguousarray(mask.ranks, dtype=np.uint32)}) as f:
                f.write(str(tmp))
        atomic_write(path, write_exr)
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
