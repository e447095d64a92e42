"""Files: atomic writes, the cache folder, and the image formats the package reads and writes.

Every file the package writes goes through :func:`atomic_write`: the content is written to a
temporary file in the target folder, given the permissions a plain ``open(path, "w")`` would give
(``0o666`` less the process umask; ``tempfile.mkstemp`` alone would leave every output ``0o600``),
and renamed into place, so a reader never sees a half-written file and an interrupted write leaves
the old file (or none).

* :func:`atomic_write`, :func:`write_text`, :func:`write_npy` -- atomic writes.
* :func:`cache_dir` -- ``$VCSAMPLER_CACHE`` or ``~/.cache/vcsampler``: masks, best-candidate sets,
  anything expensive that is generated once.
* :func:`read_rgb_exr`, :func:`write_rgb_exr` -- float32 RGB OpenEXR images (environment maps,
  references); :func:`write_png` (``uint8`` pictures) and :func:`save_figure` (matplotlib figures).
  The rank masks' own OpenEXR layout (one ``UINT`` channel) is in :mod:`vcsampler.masks.rankmask`.
"""
from __future__ import annotations

import os
import tempfile
from pathlib import Path

import numpy as np

__all__ = ["atomic_write", "write_text", "write_npy", "cache_dir", "read_rgb_exr", "write_rgb_exr",
           "write_png", "save_figure"]


def _umask() -> int:
    """The process umask, read without changing it where Linux allows (``/proc/self/status``)."""
    try:
        with open("/proc/self/status") as f:
            for line in f:
                if line.startswith("Umask:"):
                    return int(line.split()[1], 8)
    except (OSError, ValueError, IndexError):
        pass
    mask = os.umask(0o022)  # elsewhere: set and restore (not atomic across threads)
    os.umask(mask)
    return mask


def atomic_write(path, write) -> Path:
    """Call ``write(tmp_path)`` for a temporary file beside ``path``, then rename it into place.

    The temporary file is created in the target folder (created if missing), so the rename is atomic;
    before the rename it gets mode ``0o666 & ~umask``, the mode of a file made by ``open(path, "w")``.
    On any error the temporary file is removed and the error re-raised.  Returns ``path``.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp" + path.suffix, dir=path.parent)
    os.close(fd)
    try:
        write(tmp)
        os.chmod(tmp, 0o666 & ~_umask())
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise
    return path


def write_text(path, text: str) -> Path:
    """Write ``text`` to ``path`` atomically."""
    return atomic_write(path, lambda tmp: Path(tmp).write_text(text))


def write_npy(path, array) -> Path:
    """Write ``array`` as a ``.npy`` file atomically (no pickles)."""
    def write(tmp):
        with open(tmp, "wb") as f:
            np.save(f, array, allow_pickle=False)
    return atomic_write(path, write)


def cache_dir() -> Path:
    """Folder of everything generated once and reused: ``$VCSAMPLER_CACHE`` or ``~/.cache/vcsampler``."""
    return Path(os.environ.get("VCSAMPLER_CACHE") or Path.home() / ".cache" / "vcsampler")


# --------------------------------------------------------------------------------------------------
# images

def write_rgb_exr(path, img) -> Path:
    """Write an ``(H, W, 3)`` image as float32 RGB OpenEXR (ZIP compression, scanlines), atomically."""
    import OpenEXR
    arr = np.ascontiguousarray(np.asarray(img, dtype=np.float32)[..., :3])

    def write(tmp):
        header = {"compression": OpenEXR.ZIP_COMPRESSION, "type": OpenEXR.scanlineimage}
        with OpenEXR.File(header, {"RGB": arr}) as f:
            f.write(str(tmp))
    return atomic_write(path, write)


def read_rgb_exr(path, what: str = "image") -> np.ndarray:
    """The ``R``, ``G``, ``B`` channels of an OpenEXR file as ``float32 (H, W, 3)`` (``A`` is ignored).

    Raises ``FileNotFoundError`` for a missing file and ``ValueError`` naming the file (as ``what``)
    for one that is not OpenEXR, cannot be read, lacks a channel or has planes of different sizes.
    """
    path = Path(path)
    if not path.exists():
        raise FileNotFoundError(f"{what} {str(path)!r} does not exist")
    if path.suffix.lower() != ".exr":
        raise ValueError(f"{what} must be an OpenEXR (.exr) file, got {path.name!r}")
    import OpenEXR
    try:
        with OpenEXR.File(str(path), separate_channels=True) as f:
            channels = {k: np.array(v.pixels) for k, v in f.channels().items()}
    except Exception as exc:
        raise ValueError(f"{what} {str(path)!r} is not a readable OpenEXR file ({exc})") from None
    missing = [c for c in "RGB" if c not in channels]
    if missing:
        raise ValueError(f"{what} {str(path)!r} needs R, G and B channels; it has "
                         f"{', '.join(sorted(channels)) or 'none'}")
    planes = [channels[c] for c in "RGB"]
    if any(p.ndim != 2 for p in planes) or len({p.shape for p in planes}) != 1:
        raise ValueError(f"{what} {str(path)!r}: R, G, B must be 2D planes of one size")
    return np.stack([p.astype(np.float32) for p in planes], axis=-1)


def write_png(path, pixels) -> Path:
    """Write a ``uint8 (h, w, 3)`` picture as PNG, atomically."""
    path = Path(path)
    if path.suffix.lower() != ".png":
        raise ValueError(f"picture path must end in .png, got {path.name!r}")
    import matplotlib
    matplotlib.use("Agg", force=False)
    import matplotlib.image as mpimg
    return atomic_write(path, lambda tmp: mpimg.imsave(tmp, np.asarray(pixels), format="png"))


def save_figure(fig, path, **savefig_kw) -> Path:
    """``fig.savefig`` as PNG into ``path`` atomically (``savefig_kw``: ``dpi``, ``bbox_inches``, ...)."""
    return atomic_write(path, lambda tmp: fig.savefig(tmp, format="png", **savefig_kw))
