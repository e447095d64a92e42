"""Files: atomic writes, the cache folder, and the image formats the package reads and writes.

Every file the package writes goes through :func:`atomic_write`: the content is written to a
temporary file in the target folder, given the permissions a plain ``open(path, "w")`` would give
(``0o666`` less the process umask; ``tempfile.mkstemp`` alone would leave every output ``0o600``),
and renamed into place, so a reader never sees a half-written file and an interrupted write leaves
the old file (or none).

* :func:`atomic_write`, :func:`write_text`, :func:`write_npy` -- atomic writes.
* :func:`file_lock` -- an exclusive lock on a lock file (``flock``), so that several processes, runs
  or cluster workers sharing a cache never do the same work at once; the kernel releases it when
  its holder dies, so a killed worker leaves no stale lock.
* :func:`cache_dir` -- ``$VCSAMPLER_CACHE`` or ``~/.cache/vcsampler``: masks, best-candidate sets,
  anything expensive that is generated once.
* :func:`check_output`, :func:`check_output_dir` -- is an output path writable?  Asked before any
  long work, so that a bad path fails at once and nothing is half-written.
* :func:`read_rgb_image`, :func:`write_rgb_image` -- the one reader and writer of linear RGB images
  (environment maps, references): OpenEXR through the ``OpenEXR`` package (:func:`read_rgb_exr`,
  :func:`write_rgb_exr`), Radiance HDR and PFM through Mitsuba's ``mi.Bitmap`` (imported only for
  those two formats); :func:`write_png` (``uint8`` pictures) and :func:`save_figure` (matplotlib figures).
  The rank masks' own OpenEXR layout (one ``UINT`` channel) is in :mod:`vcsampler.masks.rankmask`.
"""
from __future__ import annotations

import contextlib
import json
import os
import socket
import tempfile
import time
from pathlib import Path

import numpy as np

__all__ = ["atomic_write", "check_output", "check_output_dir", "write_text", "write_npy", "file_lock", "cache_dir",
           "read_rgb_image", "write_rgb_image", "read_rgb_exr", "write_rgb_exr", "write_png", "save_figure"]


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


def _about(path: Path, exc: OSError) -> OSError:
    """``exc`` re-addressed to ``path`` (the file the caller asked for, not a temporary one)."""
    if exc.errno is None:
        return exc
    return type(exc)(exc.errno, exc.strerror, str(path))


def atomic_write(path, write) -> Path:
    """Call ``write(tmp_path)`` for a temporary file beside ``path``, then rename it into place.

    The temporary file is created in the target folder (created if missing), so the rename is atomic;
    before the rename it gets mode ``0o666 & ~umask``, the mode of a file made by ``open(path, "w")``.
    On any error the temporary file is removed and the error re-raised; an ``OSError`` names ``path``
    (never the temporary file).  Returns ``path``.
    """
    path = Path(path)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp" + path.suffix, dir=path.parent)
    except OSError as exc:
        raise _about(path, exc) from None
    os.close(fd)
    try:
        write(tmp)
        os.chmod(tmp, 0o666 & ~_umask())
        os.replace(tmp, path)
    except BaseException as exc:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        if isinstance(exc, OSError):
            raise _about(path, exc) from exc
        raise
    return path


def _check_creatable(folder: Path, p: Path, name: str) -> None:
    """The nearest existing folder at or above ``folder`` is a folder this process may write in."""
    while not folder.exists() and folder != folder.parent:
        folder = folder.parent
    if not folder.is_dir():
        raise ValueError(f"{name} {str(p)!r} cannot be written: {str(folder)!r} is not a folder")
    if not os.access(folder, os.W_OK | os.X_OK):
        raise ValueError(f"{name} {str(p)!r} cannot be written: no permission to write in {str(folder)!r}")
    try:  # what os.access cannot tell (root in a read-only or virtual file system such as /proc): try it
        fd, probe = tempfile.mkstemp(prefix=".vcsampler-probe-", dir=folder)
        os.close(fd)
        os.unlink(probe)
    except OSError as exc:
        raise ValueError(f"{name} {str(p)!r} cannot be written: {str(folder)!r} does not take new files "
                         f"({exc.strerror})") from None


def check_output(path, name: str = "output", suffixes: tuple[str, ...] | None = None) -> Path:
    """``path`` as a :class:`~pathlib.Path` once it is known that a file can be written there.

    Checked before any long work, so that a bad output path fails at once: ``ValueError`` naming
    ``name`` when the suffix is not one of ``suffixes`` (lower case, with the dot), when ``path`` is
    a folder, or when its folder cannot be created or written (a file in the way, no permission).
    Creates nothing.
    """
    p = Path(path)
    if suffixes is not None and p.suffix.lower() not in suffixes:
        allowed = suffixes[0] if len(suffixes) == 1 else f"{', '.join(suffixes[:-1])} or {suffixes[-1]}"
        raise ValueError(f"{name} must end in {allowed}, got {p.name!r}")
    if p.is_dir():
        raise ValueError(f"{name} {str(p)!r} is a folder, not a file")
    _check_creatable(p.parent, p, name)
    return p


def check_output_dir(path, name: str = "output folder") -> Path:
    """``path`` as a :class:`~pathlib.Path` once it is known that it is, or can be made, a writable folder."""
    p = Path(path)
    if p.exists() and not p.is_dir():
        raise ValueError(f"{name} {str(p)!r} is a file, not a folder")
    _check_creatable(p, p, name)
    return p


def write_text(path, text: str) -> Path:
    """Write ``text`` to ``path`` atomically."""
    return atomic_write(path, lambda tmp: Path(tmp).write_text(text))


def write_npy(path, array) -> Path:
    """Write ``array`` as a ``.npy`` file atomically (no pickles)."""
    def write(tmp):
        with open(tmp, "wb") as f:
            np.save(f, array, allow_pickle=False)
    return atomic_write(path, write)


@contextlib.contextmanager
def file_lock(path, poll_s: float = 0.05):
    """Hold an exclusive lock on the lock file ``path`` for the ``with`` block (waiting for it).

    The lock is ``flock(LOCK_EX)`` on the open file: the kernel drops it when the holder's process
    ends in any way (``kill -9`` included), so a dead holder never leaves a stale lock, on a local
    file system and on NFS v4 (where Linux maps ``flock`` to byte-range locks).  The file is created
    with the permissions of :func:`atomic_write`, holds the holder's host and pid as JSON (for
    people and tests: which process is working on what), and is removed on release.  Because a
    waiter may have opened the file just before the holder removed it, a lock taken on a file that
    is no longer the one at ``path`` is dropped and taken again.  ``poll_s``: the wait between
    attempts while another process holds it.
    """
    import fcntl
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    while True:
        fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o666 & ~_umask())
        try:
            while True:
                try:
                    fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
                    break
                except BlockingIOError:
                    time.sleep(poll_s)
            try:
                same = os.stat(path).st_ino == os.fstat(fd).st_ino
            except FileNotFoundError:
                same = False
        except BaseException:
            os.close(fd)
            raise
        if same:
            break
        os.close(fd)  # the holder before us removed that file: lock the one now at ``path``
    try:
        os.ftruncate(fd, 0)
        os.write(fd, json.dumps({"host": socket.gethostname(), "pid": os.getpid()}).encode())
        yield path
    finally:
        try:
            os.unlink(path)
        except FileNotFoundError:
            pass
        os.close(fd)  # unlink first, then release: a waiter that wins the lock re-checks the path


def lock_holder(path) -> dict | None:
    """``{"host": ..., "pid": ...}`` of the process holding the lock file ``path``, or None when free."""
    import fcntl
    try:
        fd = os.open(path, os.O_RDONLY)
    except FileNotFoundError:
        return None
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_SH | fcntl.LOCK_NB)
        except BlockingIOError:
            try:
                return json.loads(os.read(fd, 4096).decode() or "null")
            except ValueError:
                return {}
        fcntl.flock(fd, fcntl.LOCK_UN)
        return None
    finally:
        os.close(fd)


def cache_dir() -> Path:
    """Folder of everything generated once and reused: ``$VCSAMPLER_CACHE`` or ``~/.cache/vcsampler``."""
    return Path(os.environ.get("VCSAMPLER_CACHE") or Path.home() / ".cache" / "vcsampler")


# --------------------------------------------------------------------------------------------------
# images

def as_rgb(img) -> np.ndarray:
    """The ``R``, ``G``, ``B`` channels of an image as contiguous ``float32 (H, W, 3)``: an ``(H, W)`` or
    ``(H, W, 1)`` image (a monochrome variant's film) as grey RGB, channels past the third dropped;
    anything else without three channels is a ``ValueError``."""
    arr = np.asarray(img, dtype=np.float32)
    if arr.ndim == 2:
        arr = arr[..., None]
    if arr.ndim == 3 and arr.shape[2] == 1:
        arr = np.repeat(arr, 3, axis=2)
    if arr.ndim != 3 or arr.shape[2] < 3:
        raise ValueError(f"an RGB OpenEXR image must be (H, W, 3), (H, W, 1) or (H, W), got shape {arr.shape}")
    return np.ascontiguousarray(arr[..., :3])


def write_rgb_exr(path, img) -> Path:
    """Write an ``(H, W, 3)`` image (or a grey one, :func:`as_rgb`) as float32 RGB OpenEXR (ZIP
    compression, scanlines), atomically."""
    import OpenEXR
    arr = as_rgb(img)

    def write(tmp):
        header = {"compression": OpenEXR.ZIP_COMPRESSION, "type": OpenEXR.scanlineimage}
        with OpenEXR.File(header, {"RGB": arr}) as f:
            f.write(str(tmp))
    return atomic_write(path, write)


def read_rgb_exr(path, what: str = "image") -> np.ndarray:
    """The ``R``, ``G``, ``B`` channels of an OpenEXR file as ``float32 (H, W, 3)`` (``A`` is ignored); a
    file with only a luminance channel ``Y`` (a grey image, as Mitsuba's monochrome variants write and
    its ``envmap`` emitter reads) as grey RGB.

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
    if missing and "Y" in channels and not set("RGB") & set(channels):
        channels.update(R=channels["Y"], G=channels["Y"], B=channels["Y"])
        missing = []
    if missing:
        raise ValueError(f"{what} {str(path)!r} needs R, G and B channels (or Y alone); it has "
                         f"{', '.join(sorted(channels)) or 'none'}")
    planes = [channels[c] for c in "RGB"]
    if any(p.ndim != 2 for p in planes) or len({p.shape for p in planes}) != 1:
        raise ValueError(f"{what} {str(path)!r}: R, G, B must be 2D planes of one size")
    return np.stack([p.astype(np.float32) for p in planes], axis=-1)


#: the linear RGB image formats read and written by :func:`read_rgb_image` / :func:`write_rgb_image`:
#: every format Mitsuba's ``envmap`` emitter reads
RGB_IMAGE_SUFFIXES = (".exr", ".hdr", ".pfm")


def _check_rgb_suffix(path: Path, what: str) -> str:
    suffix = path.suffix.lower()
    if suffix not in RGB_IMAGE_SUFFIXES:
        raise ValueError(f"{what} must be OpenEXR (.exr), Radiance HDR (.hdr) or PFM (.pfm), got {path.name!r}")
    return suffix


def read_rgb_image(path, what: str = "image") -> np.ndarray:
    """A linear RGB image file (``.exr``, ``.hdr`` or ``.pfm``) as ``float32 (H, W, 3)``.

    OpenEXR through :func:`read_rgb_exr` (the ``R``, ``G``, ``B`` channels), Radiance HDR and PFM
    through Mitsuba's ``mi.Bitmap`` (converted to RGB; a one-channel PFM is grey).  Raises
    ``FileNotFoundError`` for a missing file and ``ValueError`` naming the file (as ``what``) for any
    other format or a file that cannot be read.
    """
    path = Path(path)
    if not path.exists():
        raise FileNotFoundError(f"{what} {str(path)!r} does not exist")
    if _check_rgb_suffix(path, what) == ".exr":
        return read_rgb_exr(path, what)
    import mitsuba as mi
    try:
        bitmap = mi.Bitmap(str(path)).convert(mi.Bitmap.PixelFormat.RGB, mi.Struct.Type.Float32, srgb_gamma=False)
    except Exception as exc:
        raise ValueError(f"{what} {str(path)!r} is not a readable {path.suffix} file "
                         f"({' '.join(str(exc).split())})") from None
    return np.array(bitmap, dtype=np.float32).reshape(bitmap.height(), bitmap.width(), 3)


def write_rgb_image(path, img) -> Path:
    """Write an ``(H, W, 3)`` image as float32 RGB ``.exr`` (:func:`write_rgb_exr`), ``.hdr`` or ``.pfm``
    (``mi.Bitmap``), atomically."""
    path = Path(path)
    if _check_rgb_suffix(path, "image path") == ".exr":
        return write_rgb_exr(path, img)
    import mitsuba as mi
    bitmap = mi.Bitmap(np.ascontiguousarray(np.asarray(img, dtype=np.float32)[..., :3]))
    return atomic_write(path, lambda tmp: bitmap.write(str(tmp)))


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
