"""Latitude-longitude environment maps: files, a procedural sky with a sun, texel geometry, importance.

Convention (the same as Mitsuba 3's ``envmap`` emitter, checked against Mitsuba 3.9.1)
------------------------------------------------------------------------------------
An environment map is a ``float32`` array ``img[y, x, c]`` of linear RGB radiance, ``H`` rows and
``W`` columns (``H >= 3``, ``W >= 2``).  Mitsuba treats the texels as *point samples* of a
bilinearly interpolated, horizontally periodic radiance function, with texel ``(x, y)`` at

    theta_y = pi * y / (H - 1)          (row 0 is the north pole +y, row H-1 the south pole)
    phi_x   = 2 pi * (x + 0.5) / W      (half-texel shift of Mitsuba >= 3.6)

and the direction (the direction *towards* the sky, in the emitter's local frame, y up)

    d = (sin(phi) sin(theta), cos(theta), -cos(phi) sin(theta)),

i.e. ``u = atan2(d_x, -d_z) / 2 pi``, ``v = acos(d_y) / pi`` (references.md).  ``phi = 0`` looks
down ``-z``, ``phi = 90 deg`` down ``+x``.  The elevation of a texel is ``90 deg - theta``.

Texel solid angles
------------------
Because the emitter interpolates bilinearly, texel ``(x, y)`` contributes to the radiance through a
tent (hat) function in ``u`` and in ``theta``.  :func:`texel_solid_angles` returns the exact integral
of that tent over the sphere, ``Omega_y = (2 pi / W) * int hat_y(theta) sin(theta) dtheta``:

    interior rows: 2 sin(theta_y) (1 - cos D) / D,     pole rows: 1 - sin(D) / D,    D = pi / (H-1),

times ``2 pi / W``.  The tents form a partition of unity, so ``sum Omega = 4 pi`` and
``sum_texels L_texel Omega_texel`` equals the integral of the emitter's radiance over the sphere
*exactly* (the power that a light set built from the texels must reproduce in expectation).

Importance
----------
:func:`importance` is the luminance times the texel's solid angle: luminance times ``sin(theta)``
(the lat-long Jacobian) in the interior rows, with the exact tent weight at the poles (where
``sin(theta) = 0`` would give a pole texel, which does emit, no chance of being chosen).
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..io import RGB_IMAGE_SUFFIXES, read_rgb_image, write_rgb_image
from ..validation import check_int, check_number, check_seed

#: Rec. 709 / sRGB luminance weights (Mitsuba's ``luminance()``)
LUMINANCE_WEIGHTS = np.array([0.212671, 0.715160, 0.072169])


# --------------------------------------------------------------------------------------------------
# validation

def check_envmap(img, name: str = "envmap") -> np.ndarray:
    """``img`` as a C-contiguous ``float32`` array ``(H, W, 3)``; ValueError for a bad shape or value.

    Requires ``H >= 3`` and ``W >= 2`` (Mitsuba's minimum), finite and non-negative radiance.
    """
    arr = np.asarray(img)
    if arr.dtype == object or not (np.issubdtype(arr.dtype, np.floating) or np.issubdtype(arr.dtype, np.integer)):
        raise ValueError(f"{name} must be a numeric array of shape (H, W, 3), got dtype {arr.dtype}")
    if arr.ndim != 3 or arr.shape[2] != 3:
        raise ValueError(f"{name} must have shape (H, W, 3) (lat-long RGB), got shape {arr.shape}")
    h, w = arr.shape[:2]
    if h < 3 or w < 2:
        raise ValueError(f"{name} must be at least 3 rows x 2 columns, got {h}x{w}")
    arr = np.ascontiguousarray(arr, dtype=np.float32)
    if not np.all(np.isfinite(arr)):
        bad = int(np.count_nonzero(~np.isfinite(arr)))
        raise ValueError(f"{name} has {bad} non-finite (NaN or infinite) values; radiance must be finite")
    if np.any(arr < 0):
        raise ValueError(f"{name} has negative values (min {float(arr.min()):g}); radiance must be >= 0")
    return arr


def _check_size(height, width) -> tuple[int, int]:
    return check_int(height, "height", 3), check_int(width, "width", 2)


# --------------------------------------------------------------------------------------------------
# texel geometry

def texel_angles(height: int, width: int) -> tuple[np.ndarray, np.ndarray]:
    """``(theta (H,), phi (W,))`` of the texel centres in radians (module docstring)."""
    h, w = _check_size(height, width)
    theta = np.pi * np.arange(h) / (h - 1)
    phi = 2.0 * np.pi * (np.arange(w) + 0.5) / w
    return theta, phi


def angles_to_direction(theta, phi) -> np.ndarray:
    """Unit vectors ``(..., 3)`` towards the sky for polar angle ``theta`` and azimuth ``phi``."""
    theta = np.asarray(theta, dtype=np.float64)
    phi = np.asarray(phi, dtype=np.float64)
    st = np.sin(theta)
    return np.stack(np.broadcast_arrays(np.sin(phi) * st, np.cos(theta), -np.cos(phi) * st), axis=-1)


def direction_to_angles(d) -> tuple[np.ndarray, np.ndarray]:
    """``(theta, phi)`` of directions ``d (..., 3)`` (need not be normalised); phi in [0, 2 pi)."""
    d = np.asarray(d, dtype=np.float64)
    n = np.linalg.norm(d, axis=-1)
    if np.any(n == 0) or not np.all(np.isfinite(n)):
        raise ValueError("directions must be finite and non-zero")
    theta = np.arccos(np.clip(d[..., 1] / n, -1.0, 1.0))
    phi = np.mod(np.arctan2(d[..., 0], -d[..., 2]), 2.0 * np.pi)
    return theta, phi


def texel_directions(height: int, width: int) -> np.ndarray:
    """``(H, W, 3)`` unit directions of the texel centres (towards the sky, emitter frame)."""
    theta, phi = texel_angles(height, width)
    return angles_to_direction(theta[:, None], phi[None, :])


def direction_to_texel(d, height: int, width: int) -> tuple[np.ndarray, np.ndarray]:
    """Continuous texel coordinates ``(x, y)`` of directions: ``x`` in [-0.5, W - 0.5), ``y`` in [0, H-1]."""
    h, w = _check_size(height, width)
    theta, phi = direction_to_angles(d)
    x = np.mod(phi / (2.0 * np.pi) * w, w) - 0.5
    y = theta / np.pi * (h - 1)
    return x, y


def row_solid_angles(height: int, width: int) -> np.ndarray:
    """``(H,)`` solid angle of one texel of each row: the exact tent integral (module docstring)."""
    h, w = _check_size(height, width)
    step = np.pi / (h - 1)
    theta = step * np.arange(h)
    rows = 2.0 * np.sin(theta) * (1.0 - np.cos(step)) / step
    rows[0] = rows[-1] = 1.0 - np.sin(step) / step
    return rows * (2.0 * np.pi / w)


def texel_solid_angles(height: int, width: int) -> np.ndarray:
    """``(H, W)`` solid angle (steradians) of each texel; they sum to ``4 pi``."""
    h, w = _check_size(height, width)
    return np.repeat(row_solid_angles(h, w)[:, None], w, axis=1)


def sample_texel_footprint(rows, cols, height: int, width: int, rng) -> tuple[np.ndarray, np.ndarray]:
    """Random directions inside texels' bilinear footprints, and their solid-angle weights.

    For texel ``c = (rows[i], cols[i])`` the direction ``w`` is drawn with the (normalised) density of
    the texel's tent ``hat_c`` (triangular in ``phi`` over +-1 texel, triangular in ``theta`` over +-1
    row, one-sided at the poles), and ``weight = dphi * dtheta_eff * sin(theta(w))`` with
    ``dtheta_eff = D`` (``D/2`` in the pole rows).  Then for every function ``g``

        E[g(w) * weight] = int hat_c(w) g(w) dw,     in particular  E[weight] = Omega_c,

    so ``sum_c L_c g(w_c) weight_c`` is an unbiased estimate of the integral of ``g`` against the
    *continuous* (bilinearly interpolated) radiance of Mitsuba's envmap emitter, not just of its
    texel quadrature.  Returns ``(directions (n, 3), weights (n,))``.
    """
    h, w = _check_size(height, width)
    rows = np.asarray(rows, dtype=np.int64).ravel()
    cols = np.asarray(cols, dtype=np.int64).ravel()
    n = rows.size
    u = rng.random((n, 4))
    step = np.pi / (h - 1)
    dphi = 2.0 * np.pi / w
    tx = u[:, 0] + u[:, 1] - 1.0
    ty = u[:, 2] + u[:, 3] - 1.0
    phi = (cols + 0.5 + tx) * dphi
    theta = (rows + ty) * step
    north, south = rows == 0, rows == h - 1
    theta = np.where(north, np.abs(ty) * step, theta)
    theta = np.where(south, np.pi - np.abs(ty) * step, theta)
    eff = np.where(north | south, 0.5 * step, step)
    return angles_to_direction(theta, phi), dphi * eff * np.sin(theta)


def luminance(img) -> np.ndarray:
    """Rec. 709 luminance ``(H, W)`` (float64) of an RGB map."""
    arr = np.asarray(img, dtype=np.float64)
    return arr @ LUMINANCE_WEIGHTS


def total_power(img) -> np.ndarray:
    """``sum_texels L * Omega`` per RGB channel: the integral of the map's radiance over the sphere."""
    arr = check_envmap(img)
    omega = texel_solid_angles(*arr.shape[:2])
    return np.einsum("hwc,hw->c", arr.astype(np.float64), omega)


def importance(img, blur: float = 0.0, clamp: float | None = None) -> np.ndarray:
    """Importance image ``(H, W)`` (float64): luminance times the texel's solid angle (~ sin(theta)).

    Parameters
    ----------
    img : (H, W, 3) radiance
    blur : float >= 0
        Standard deviation in texels of a Gaussian blur applied to the luminance first (periodic in
        x, clamped at the poles).  Spreads samples around very small, very bright features.
    clamp : float > 0, optional
        Upper bound applied to the (blurred) luminance before the Jacobian: limits how many samples a
        bright sun can take.  Any importance gives unbiased Horvitz-Thompson weights as long as it is
        positive wherever the radiance is.
    """
    arr = check_envmap(img)
    blur = check_number(blur, "blur", 0)
    lum = luminance(arr)
    if blur > 0:
        from scipy.ndimage import gaussian_filter
        lum = gaussian_filter(lum, blur, mode=("nearest", "wrap"))
    if clamp is not None:
        lum = np.minimum(lum, check_number(clamp, "clamp (or None)", 0, open_low=True))
    return np.maximum(lum, 0.0) * texel_solid_angles(*arr.shape[:2])


# --------------------------------------------------------------------------------------------------
# files

def read_envmap(path) -> np.ndarray:
    """Read a lat-long RGB environment map -- OpenEXR (``.exr``), Radiance HDR (``.hdr``) or PFM
    (``.pfm``), the formats of Mitsuba's ``envmap`` emitter -- as ``float32 (H, W, 3)``.

    An OpenEXR file must have ``R``, ``G`` and ``B`` channels (an ``A`` channel is ignored); every map
    must have at least 3x2 pixels with finite, non-negative values; anything else raises a
    ``ValueError`` naming the file (:func:`vcsampler.io.read_rgb_image`).
    """
    img = read_rgb_image(path, "environment map")
    return check_envmap(img, name=f"environment map {str(Path(path))!r}")


def write_envmap(path, img) -> Path:
    """Write ``img (H, W, 3)`` as a float32 RGB ``.exr``, ``.hdr`` or ``.pfm`` file, atomically."""
    arr = check_envmap(img)
    path = Path(path)
    if path.suffix.lower() not in RGB_IMAGE_SUFFIXES:
        raise ValueError(f"environment map path must end in {', '.join(RGB_IMAGE_SUFFIXES)}, got {path.name!r}")
    return write_rgb_image(path, arr)


# --------------------------------------------------------------------------------------------------
# procedural maps

def constant_envmap(width: int = 64, height: int = 32, radiance=(1.0, 1.0, 1.0)) -> np.ndarray:
    """A map of constant radiance (a white furnace for ``radiance = 1``)."""
    h, w = _check_size(height, width)
    rgb = np.asarray(radiance, dtype=np.float32).reshape(-1)
    if rgb.size == 1:
        rgb = np.repeat(rgb, 3)
    return check_envmap(np.broadcast_to(rgb, (h, w, 3)).copy())


def _value_noise(h: int, w: int, seed: int, cells: int = 8, octaves: int = 4) -> np.ndarray:
    """Periodic-in-x fractal value noise in [0, 1] on an (h, w) grid (for clouds)."""
    rng = np.random.default_rng(seed)
    out = np.zeros((h, w))
    amp, total = 1.0, 0.0
    for o in range(octaves):
        ny, nx = cells * 2 ** o // 2 + 2, cells * 2 ** o
        grid = rng.random((ny, nx))
        ys = np.linspace(0, ny - 1, h)
        xs = np.arange(w) / w * nx
        y0 = np.minimum(np.floor(ys).astype(int), ny - 2)
        x0 = np.floor(xs).astype(int) % nx
        x1 = (x0 + 1) % nx
        ty = (ys - y0)[:, None]
        tx = (xs - np.floor(xs))[None, :]
        ty, tx = ty * ty * (3 - 2 * ty), tx * tx * (3 - 2 * tx)
        top = grid[y0][:, x0] * (1 - tx) + grid[y0][:, x1] * tx
        bot = grid[y0 + 1][:, x0] * (1 - tx) + grid[y0 + 1][:, x1] * tx
        out += amp * (top * (1 - ty) + bot * ty)
        total += amp
        amp *= 0.5
    return out / total


def sky_envmap(width: int = 256, height: int = 128, sun_elevation: float = 35.0, sun_azimuth: float = 60.0,
               sun_radiance: float = 2000.0, sun_radius: float = 1.0, sky_radiance: float = 1.0,
               turbidity: float = 3.0, ground_albedo: float = 0.3, clouds: float = 0.0,
               seed: int = 0) -> np.ndarray:
    """A procedural lat-long sky with a sun, ``float32 (height, width, 3)`` in the Mitsuba convention.

    Not a physical sky model, but with the features that matter for light sampling: a blue zenith
    fading to a bright, hazy horizon, a forward-scattering glow around the sun, a dim ground, optional
    clouds, and a small, very bright sun disk (high dynamic range: by default the sun carries about as
    much power as the whole sky from ~0.05 % of the sphere).

    Parameters
    ----------
    width, height : map size (``height >= 3``, ``width >= 2``); 2:1 is the usual aspect.
    sun_elevation : degrees above the horizon, in [-90, 90].
    sun_azimuth : degrees; 0 looks down ``-z``, 90 down ``+x`` (module docstring).
    sun_radiance : radiance of the sun disk (>= 0; 0 removes the sun).
    sun_radius : angular radius of the disk in degrees, > 0.  A disk smaller than a texel still lights
        the texel nearest to its centre: the sun's radiance is then scaled so that its power
        (radiance times disk solid angle) is kept.
    sky_radiance : overall scale of the sky (zenith radiance ~ 0.4 * sky_radiance).
    turbidity : >= 1; more turbidity = whiter, brighter horizon and a wider sun glow.
    ground_albedo : in [0, 1]; the ground (below the horizon) reflects this fraction of the sky.
    clouds : coverage in [0, 1] of grey clouds (seeded value noise); 0 = clear sky.
    seed : integer >= 0, only used by the clouds.
    """
    h, w = _check_size(height, width)
    params = {"sun_elevation": (sun_elevation, -90, 90), "sun_azimuth": (sun_azimuth, -1e9, 1e9),
              "sun_radiance": (sun_radiance, 0, math.inf), "sky_radiance": (sky_radiance, 0, math.inf),
              "turbidity": (turbidity, 1, 100), "ground_albedo": (ground_albedo, 0, 1),
              "clouds": (clouds, 0, 1), "sun_radius": (sun_radius, 1e-6, 45)}
    vals = {}
    for nm, (v, lo, hi) in params.items():
        vals[nm] = check_number(v, nm, lo, hi)
    seed = check_seed(seed)

    theta, phi = texel_angles(h, w)
    dirs = angles_to_direction(theta[:, None], phi[None, :])          # (h, w, 3)
    s_th = math.radians(90.0 - vals["sun_elevation"])
    s_ph = math.radians(vals["sun_azimuth"])
    sun = angles_to_direction(s_th, s_ph)
    cos_gamma = np.clip(dirs @ sun, -1.0, 1.0)
    gamma = np.arccos(cos_gamma)                                       # angle to the sun
    elev = np.pi / 2 - theta[:, None] + 0 * phi[None, :]              # (h, w)
    t = vals["turbidity"]

    up = np.clip(np.sin(np.maximum(elev, 0.0)), 0.0, 1.0)
    zenith = np.array([0.22, 0.38, 0.85])
    horizon = np.array([0.85, 0.88, 0.95])
    haze = np.exp(-up * (6.0 / t))[..., None]                          # 1 at the horizon
    sky = zenith * (1 - haze) + horizon * haze * (0.6 + 0.1 * t)
    glow_width = math.radians(4.0 + 3.0 * t)
    glow = (0.5 + 0.15 * t) * np.exp(-gamma / glow_width) + 0.15 * (1 + cos_gamma ** 2)
    sky = sky * (1.0 + glow[..., None] * np.array([1.0, 0.9, 0.7]))
    if vals["clouds"] > 0:
        n = _value_noise(h, w, seed)
        cover = np.clip((n - (1 - vals["clouds"])) / 0.15, 0, 1)[..., None]
        sky = sky * (1 - cover) + cover * np.array([0.75, 0.75, 0.78]) * (0.7 + 0.6 * haze)
    # ground: a dim diffuse reflector of the sky, darker away from the horizon
    mean_sky = sky[elev > 0].mean(axis=0) if np.any(elev > 0) else np.full(3, 0.5)
    ground = vals["ground_albedo"] * mean_sky * np.array([1.0, 0.9, 0.75]) * (0.6 + 0.4 * np.exp(elev * 4.0))[..., None]
    img = np.where((elev > 0)[..., None], sky, ground) * vals["sky_radiance"]

    if vals["sun_radiance"] > 0:
        r = math.radians(vals["sun_radius"])
        disk = gamma <= r
        omega = texel_solid_angles(h, w)
        want = vals["sun_radiance"] * 2 * np.pi * (1 - math.cos(r))   # the disk's power
        if not np.any(disk):                                          # smaller than a texel
            disk = gamma == gamma.min()
        got = omega[disk].sum()
        # keep the disk's power whatever the resolution (coarse maps round the disk to texels)
        img[disk] += np.array([1.0, 0.95, 0.88]) * (want / got)
    return check_envmap(img.astype(np.float32))
