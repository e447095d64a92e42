"""Write the meshes and textures of the example scene files in ``scenes/`` (procedural, numpy only).

``python scenes/make_assets.py [FOLDER]`` writes into ``FOLDER`` (default ``scenes/assets``):

* ``torus.ply`` -- a torus (radii 1 and 0.35, 48 x 24 segments) as binary PLY with normals and UVs;
* ``blob.obj`` -- a sphere with a smooth bump pattern (32 x 16 segments) as Wavefront OBJ with normals;
* ``rings.png`` -- a 64 x 64 sRGB texture of rings and a checkerboard (the torus' diffuse colour);
* ``sky.exr`` -- a 128 x 64 lat-long HDR sky (blue gradient, a warm sun spot) as RGB OpenEXR;
* ``sun_sky.exr`` -- a 256 x 128 lat-long HDR sky with clouds, a skyline and a small, very bright sun (the
  environment of ``heldout/lens_envmap.xml``);
* ``grass.ply`` -- 900 thin, slightly bent grass blades (two triangles each) on a 2 x 2 patch (the blades
  of ``heldout/grass.xml``);
* ``smoke.vol`` -- a 32^3 density grid of a few soft puffs with a ragged edge, in Mitsuba's binary
  ``.vol`` format (the medium of ``heldout/smoke.xml``).

The same files come out every time (the blades and puffs from fixed-seed numpy generators); the
checked-in copies are these files.
"""
from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from vcsampler.io import atomic_write, write_png, write_rgb_exr  # noqa: E402


def torus(n_major: int = 48, n_minor: int = 24, r_major: float = 1.0, r_minor: float = 0.35):
    """``(positions, normals, uvs, triangles)`` of a torus around the y axis."""
    u = np.arange(n_major + 1) / n_major
    v = np.arange(n_minor + 1) / n_minor
    uu, vv = np.meshgrid(u, v, indexing="ij")
    a, b = 2 * np.pi * uu, 2 * np.pi * vv
    centre = np.stack([np.cos(a), np.zeros_like(a), np.sin(a)], -1)
    normal = np.stack([np.cos(a) * np.cos(b), np.sin(b), np.sin(a) * np.cos(b)], -1)
    pos = r_major * centre + r_minor * normal
    uv = np.stack([uu, vv], -1)
    return _grid(pos, normal, uv, n_major, n_minor)


def blob(n_lon: int = 32, n_lat: int = 16, bumps: float = 0.08):
    """``(positions, normals, uvs, triangles)`` of a unit sphere with a smooth bump pattern."""
    u = np.arange(n_lon + 1) / n_lon
    v = np.arange(n_lat + 1) / n_lat
    uu, vv = np.meshgrid(u, v, indexing="ij")
    phi, theta = 2 * np.pi * uu, np.pi * vv
    d = np.stack([np.sin(theta) * np.cos(phi), np.cos(theta), np.sin(theta) * np.sin(phi)], -1)
    r = 1.0 + bumps * np.sin(5 * phi) * np.sin(3 * theta) ** 2
    pos = d * r[..., None]
    # normals from the mesh itself (finite differences of the grid), then normalised
    dpu = np.gradient(pos, axis=0)
    dpv = np.gradient(pos, axis=1)
    nrm = np.cross(dpv, dpu)
    length = np.linalg.norm(nrm, axis=-1, keepdims=True)
    nrm = np.where(length > 1e-9, nrm / np.maximum(length, 1e-12), d)
    nrm = np.where(np.sum(nrm * d, axis=-1, keepdims=True) < 0, -nrm, nrm)  # outward
    return _grid(pos, nrm, np.stack([uu, vv], -1), n_lon, n_lat)


def _grid(pos, nrm, uv, n, m):
    idx = np.arange((n + 1) * (m + 1)).reshape(n + 1, m + 1)
    a, b, c, d = idx[:-1, :-1], idx[1:, :-1], idx[1:, 1:], idx[:-1, 1:]
    tris = np.concatenate([np.stack([a, b, c], -1).reshape(-1, 3), np.stack([a, c, d], -1).reshape(-1, 3)])
    return (pos.reshape(-1, 3).astype(np.float32), nrm.reshape(-1, 3).astype(np.float32),
            uv.reshape(-1, 2).astype(np.float32), tris.astype(np.int32))


def write_ply(path, pos, nrm, uv, tris) -> Path:
    """Binary little-endian PLY with x y z nx ny nz u v per vertex and triangle faces."""
    header = ("ply\nformat binary_little_endian 1.0\n"
              f"element vertex {len(pos)}\n" + "".join(f"property float {p}\n" for p in
                                                       ("x", "y", "z", "nx", "ny", "nz", "u", "v"))
              + f"element face {len(tris)}\nproperty list uchar int vertex_indices\nend_header\n").encode()
    verts = np.concatenate([pos, nrm, uv], axis=1).astype("<f4").tobytes()
    face = np.zeros(len(tris), dtype=[("n", "u1"), ("i", "<i4", 3)])
    face["n"], face["i"] = 3, tris
    return atomic_write(path, lambda tmp: Path(tmp).write_bytes(header + verts + face.tobytes()))


def write_obj(path, pos, nrm, uv, tris) -> Path:
    lines = ["# blob: a bumpy sphere written by scenes/make_assets.py"]
    lines += [f"v {x:.6f} {y:.6f} {z:.6f}" for x, y, z in pos]
    lines += [f"vt {s:.6f} {t:.6f}" for s, t in uv]
    lines += [f"vn {x:.6f} {y:.6f} {z:.6f}" for x, y, z in nrm]
    lines += ["f " + " ".join(f"{i + 1}/{i + 1}/{i + 1}" for i in t) for t in tris]
    return atomic_write(path, lambda tmp: Path(tmp).write_text("\n".join(lines) + "\n"))


def rings_texture(size: int = 64) -> np.ndarray:
    """``uint8 (size, size, 3)``: concentric rings over a checkerboard, in warm and cool colours."""
    y, x = (np.mgrid[0:size, 0:size] + 0.5) / size
    rings = 0.5 + 0.5 * np.cos(2 * np.pi * 6 * np.hypot(x - 0.5, y - 0.5))
    check = ((np.floor(x * 8) + np.floor(y * 8)) % 2)[..., None]
    warm, cool = np.array([0.85, 0.45, 0.2]), np.array([0.2, 0.45, 0.75])
    rgb = (rings[..., None] * warm + (1 - rings[..., None]) * cool) * (0.6 + 0.4 * check)
    return np.round(np.clip(rgb, 0, 1) * 255).astype(np.uint8)


def sky_map(width: int = 128, height: int = 64) -> np.ndarray:
    """``float32 (height, width, 3)`` lat-long HDR sky: zenith-to-horizon gradient, a sun spot, dark ground."""
    v = (np.arange(height) + 0.5) / height
    u = (np.arange(width) + 0.5) / width
    theta = np.pi * v[:, None] * np.ones((1, width))
    phi = 2 * np.pi * u[None, :] * np.ones((height, 1))
    up = np.cos(theta)
    sky = np.where(up[..., None] > 0,
                   np.array([0.35, 0.55, 1.0]) * (0.4 + 0.6 * up[..., None]) + 0.3 * (1 - up[..., None]),
                   np.array([0.08, 0.07, 0.06]))
    sun_dir = np.array([np.sin(0.9) * np.cos(1.2), np.cos(0.9), np.sin(0.9) * np.sin(1.2)])
    d = np.stack([np.sin(theta) * np.cos(phi), np.cos(theta), np.sin(theta) * np.sin(phi)], -1)
    cosang = np.clip(d @ sun_dir, -1, 1)
    sun = np.exp((cosang - 1) / 0.002)[..., None] * np.array([60.0, 50.0, 38.0])
    return (sky + sun).astype(np.float32)


def sun_sky(width: int = 256, height: int = 128) -> np.ndarray:
    """``float32 (height, width, 3)`` lat-long HDR sky in Mitsuba's ``envmap`` convention (row 0 = +y): a blue
    gradient, soft clouds, a dark skyline of blocks along the horizon, dark ground and a small, very bright sun
    (about 2.5 degrees across, ~90 % of the light)."""
    v = (np.arange(height) + 0.5) / height
    u = (np.arange(width) + 0.5) / width
    theta = np.pi * v[:, None] * np.ones((1, width))          # 0 at the zenith (+y)
    phi = 2 * np.pi * u[None, :] * np.ones((height, 1))
    d = np.stack([np.sin(theta) * np.sin(phi), np.cos(theta), -np.sin(theta) * np.cos(phi)], -1)
    up = d[..., 1]
    elev = np.arcsin(np.clip(up, -1, 1))
    sky = np.array([0.25, 0.45, 1.0]) * (0.35 + 0.65 * np.clip(up, 0, 1)[..., None]) \
        + np.array([0.45, 0.42, 0.38]) * (1 - np.clip(up, 0, 1)[..., None]) ** 4
    # soft clouds: a fixed sum of bumps in (phi, elevation)
    clouds = np.zeros_like(up)
    for cphi, celev, w, h, a in ((0.6, 0.35, 0.35, 0.08, 1.2), (2.1, 0.22, 0.5, 0.06, 1.0),
                                 (3.4, 0.5, 0.3, 0.1, 0.9), (4.6, 0.28, 0.45, 0.07, 1.3),
                                 (5.6, 0.6, 0.25, 0.09, 0.8)):
        dphi = np.angle(np.exp(1j * (phi - cphi)))
        clouds += a * np.exp(-0.5 * ((dphi / w) ** 2 + ((elev - celev) / h) ** 2))
    sky = sky + clouds[..., None] * np.array([0.9, 0.9, 0.92])
    # skyline: blocks of fixed heights along the horizon (48 blocks around the circle)
    k = np.floor(phi / (2 * np.pi) * 48).astype(int) % 48
    heights = 0.02 + 0.09 * (0.5 + 0.5 * np.sin(2.3 * np.arange(48) + 0.7 * np.arange(48) ** 1.3))
    skyline = (elev < heights[k]) & (elev >= 0)
    sky = np.where(skyline[..., None], np.array([0.06, 0.055, 0.05]), sky)
    ground = np.array([0.12, 0.1, 0.08]) * (0.6 + 0.4 * np.clip(-up, 0, 1))[..., None]
    sky = np.where(up[..., None] < 0, ground, sky)
    # the sun: elevation 40 degrees, a disk of radius ~1.25 degrees with a smooth edge
    se, sp = np.radians(40.0), np.radians(215.0)
    sun_dir = np.array([np.cos(se) * np.sin(sp), np.sin(se), -np.cos(se) * np.cos(sp)])
    ang = np.arccos(np.clip(d @ sun_dir, -1, 1))
    sun = np.clip((np.radians(1.25) - ang) / np.radians(0.7) + 0.5, 0, 1)[..., None] \
        * np.array([3000.0, 2700.0, 2300.0])
    return (sky + sun).astype(np.float32)


def grass(blades: int = 900, seed: int = 7):
    """``(positions, normals, uvs, triangles)`` of thin grass blades on ``[-1, 1]^2`` (y up): each blade
    a bent strip of two triangles, 4-12 mm wide at its root, 0.15-0.45 tall, tip offset by its lean."""
    rng = np.random.default_rng(seed)
    pos, tris = [], []
    for _ in range(blades):
        x, z = rng.uniform(-1, 1, 2)
        h, w = rng.uniform(0.15, 0.45), rng.uniform(0.004, 0.012)
        a = rng.uniform(0, np.pi)  # the blade's facing direction
        lean = rng.normal(0, 0.08, 2)
        side = np.array([np.cos(a), 0, np.sin(a)]) * w / 2
        root = np.array([x, 0, z])
        mid = root + np.array([lean[0] * 0.4, h * 0.55, lean[1] * 0.4])
        tip = root + np.array([lean[0], h, lean[1]])
        i = len(pos)
        pos += [root - side, root + side, mid - side * 0.7, mid + side * 0.7, tip]
        tris += [[i, i + 1, i + 3], [i, i + 3, i + 2], [i + 2, i + 3, i + 4]]
    pos = np.array(pos, dtype=np.float32)
    tris = np.array(tris, dtype=np.int32)
    e1, e2 = pos[tris[:, 1]] - pos[tris[:, 0]], pos[tris[:, 2]] - pos[tris[:, 0]]
    fn = np.cross(e1, e2)
    nrm = np.zeros_like(pos)
    for k in range(3):
        np.add.at(nrm, tris[:, k], fn)
    nrm /= np.maximum(np.linalg.norm(nrm, axis=1, keepdims=True), 1e-12)
    uv = np.zeros((len(pos), 2), dtype=np.float32)
    return pos, nrm.astype(np.float32), uv, tris


def smoke_density(res: int = 32, seed: int = 3) -> np.ndarray:
    """``float32 (res, res, res)`` density in [0, 1] (index order z, y, x): five Gaussian puffs whose sum
    is cut by a band of value noise, so the medium has soft cores and a ragged, wispy edge."""
    rng = np.random.default_rng(seed)
    c = (np.arange(res) + 0.5) / res
    z, y, x = np.meshgrid(c, c, c, indexing="ij")
    d = np.zeros((res, res, res))
    for _ in range(5):
        m, r = rng.uniform(0.3, 0.7, 3), rng.uniform(0.1, 0.2)
        d += np.exp(-((x - m[0]) ** 2 + (y - m[1]) ** 2 + (z - m[2]) ** 2) / (2 * r * r))
    coarse = rng.uniform(0, 1, (9, 9, 9))
    idx = np.clip((np.stack([z, y, x]) * 8).astype(int), 0, 7)
    frac = np.stack([z, y, x]) * 8 - idx
    noise = np.zeros_like(d)
    for corner in range(8):  # trilinear value noise
        o = [(corner >> k) & 1 for k in range(3)]
        wgt = np.prod([frac[k] if o[k] else 1 - frac[k] for k in range(3)], axis=0)
        noise += wgt * coarse[idx[0] + o[0], idx[1] + o[1], idx[2] + o[2]]
    return np.clip(d * (0.4 + noise) - 0.35, 0, 1).astype(np.float32)


def write_vol(path, density) -> Path:
    """Mitsuba's binary grid volume (``VOL``, version 3, float32, one channel, the unit-cube bounds)."""
    zr, yr, xr = density.shape
    header = b"VOL" + bytes([3]) + np.array([1, xr, yr, zr, 1], "<i4").tobytes()
    header += np.array([0, 0, 0, 1, 1, 1], "<f4").tobytes()
    data = np.ascontiguousarray(density, dtype="<f4").tobytes()
    return atomic_write(path, lambda tmp: Path(tmp).write_bytes(header + data))


def main(folder=None) -> Path:
    out = Path(folder) if folder else Path(__file__).resolve().parent / "assets"
    write_ply(out / "torus.ply", *torus())
    write_obj(out / "blob.obj", *blob())
    write_png(out / "rings.png", rings_texture())
    write_rgb_exr(out / "sky.exr", sky_map())
    write_rgb_exr(out / "sun_sky.exr", sun_sky())
    write_ply(out / "grass.ply", *grass())
    write_vol(out / "smoke.vol", smoke_density())
    return out


if __name__ == "__main__":
    print(main(sys.argv[1] if len(sys.argv) > 1 else None))
