"""The harness's test scenes, built procedurally as Mitsuba scene dicts (nothing downloaded).

Each scene stresses other sample dimensions:

``cornell``
    The Cornell box (``mi.cornell_box()`` geometry), area light, ``path`` tracer with ``max_depth``
    8: pixel jitter plus many bounce dimensions.
``envmap``
    A diffuse and a glossy (rough conductor) sphere on a diffuse ground, lit only by a procedural
    HDR sky with a sun (``vcsampler.envlight.envmap.sky_envmap``, written once as an OpenEXR file into the
    asset cache), ``direct`` integrator (one emitter and one BSDF sample, MIS): the emitter sample
    goes through the envmap's hierarchical warp.
``dof_motion``
    A thin-lens camera (aperture dimension) with an open shutter (time dimension) looking at a
    grid of thin cylinders in and out of focus (high frequencies) in front of a wall whose stripe
    texture moves with time.  Mitsuba 3 has no animated transforms, so the motion is a texture
    translated by ``si.time`` (the :class:`MovingStripes` texture plugin, registered by
    :func:`register_plugins`).  ``direct`` integrator, area light plus a dim constant sky.
``soft_shadow``
    A checkerboard plane under a small spherical area light with a sphere occluder between them:
    soft shadows, ``direct`` integrator with one emitter sample and no BSDF sample, so the
    integrand is smooth in the two light-sample dimensions (where blue noise should show best).
``textured_light``
    A copper and a plastic sphere on a rough-plastic floor lit by a rectangular area light whose
    radiance is a checkered float bitmap (written by the project), ``direct`` integrator with MIS: glossy
    lobes (BSDF sampling of two GGX/Beckmann surfaces) against a light with sharp radiance edges
    inside it (emitter sampling is by area, blind to the texture).
``bokeh``
    A thin lens with a wide aperture focused on a cube; small bright spheres far behind and in
    front of the focal plane become disks of confusion, a checkered floor blurs with depth:
    the aperture dimension dominates, ``direct`` integrator with MIS.
``room``
    A closed room with a procedural wood-grain floor texture (a float bitmap written by the project), a
    ceiling panel light and a small bright sphere light, ``path`` tracer with ``max_depth`` 7:
    indirect light through many bounce dimensions, two lights of very different sizes.

All films are ``hdrfilm`` with a box reconstruction filter (radius 0.5 px, no border): every
sample lands in exactly one pixel, so the per-pixel error is what the sampler's screen-space
ordering controls.  The sampler dict is inserted by :func:`scene_dict`.
"""
from __future__ import annotations

from pathlib import Path

from ..validation import check_int

SCENES = ("cornell", "envmap", "dof_motion", "soft_shadow", "textured_light", "bokeh", "room")
SCENE_VERSION = 2  # bump when a scene changes: it is part of every cache key
MIN_SIZE, MAX_SIZE = 8, 1024

DESCRIPTIONS = {
    "cornell": "Cornell box, area light, path tracing (max_depth 8): pixel jitter + many bounce dimensions",
    "envmap": "diffuse + glossy spheres lit only by an HDR sky-with-sun envmap, direct illumination (MIS)",
    "dof_motion": "thin lens (aperture) + open shutter (time, moving stripe texture), thin cylinders",
    "soft_shadow": "checkerboard plane, small spherical light, sphere occluder: smooth soft shadows",
    "textured_light": "glossy copper + plastic spheres under a checker-textured area light, direct (MIS)",
    "bokeh": "wide-aperture thin lens: out-of-focus bright spheres and floor, aperture dimension dominates",
    "room": "room with wood-grain floor texture, panel + small sphere lights, path tracing (max_depth 7)",
}


def check_scene(name: str) -> str:
    if name not in SCENES:
        raise ValueError(f"scene must be one of {', '.join(SCENES)}; got {name!r}")
    return name


def check_size(size) -> int:
    """The film side in pixels: an integer in ``[MIN_SIZE, MAX_SIZE]``."""
    return check_int(size, "size (pixels)", MIN_SIZE, MAX_SIZE)


# --------------------------------------------------------------------------------------------------
# plugins and assets

_registered: set = set()


def register_plugins() -> None:
    """Register the :class:`MovingStripes` texture (``moving_stripes``) with the active variant (once per
    variant: RGB, monochrome and spectral ones alike)."""
    import drjit as dr
    import mitsuba as mi
    if mi.variant() in _registered:
        return

    class MovingStripes(mi.Texture):
        """Vertical stripes ``u * freq`` translated by ``speed * time``: motion blur without animation."""

        def __init__(self, props):
            mi.Texture.__init__(self, props)
            self.freq = float(props.get("freq", 6.0))
            self.speed = float(props.get("speed", 0.08))
            self.bright = float(props.get("bright", 0.8))
            self.dark = float(props.get("dark", 0.05))

        def _value(self, si):
            u = si.uv.x + self.speed * si.time
            odd = (mi.Int32(dr.floor(u * self.freq)) & 1) == 1
            return dr.select(odd, self.dark, self.bright)

        def eval(self, si, active=True):
            # grey: the same value at every wavelength, so one spectrum type serves every variant
            return mi.UnpolarizedSpectrum(self._value(si))

        def eval_1(self, si, active=True):
            return mi.Float(self._value(si))

        def mean(self):
            return 0.5 * (self.bright + self.dark)

        def traverse(self, callback):
            pass

        def to_string(self):
            return f"MovingStripes[freq={self.freq}, speed={self.speed}]"

    mi.register_texture("moving_stripes", lambda props: MovingStripes(props))
    _registered.add(mi.variant())


ENVMAP_FILE = "sky_sun_256x128_v1.exr"


def envmap_path(assets_dir) -> Path:
    """The sky-with-sun EXR (written on first use into ``assets_dir``, atomically)."""
    path = Path(assets_dir) / ENVMAP_FILE
    if not path.exists():
        from ..envlight.envmap import sky_envmap, write_envmap
        img = sky_envmap(width=256, height=128, sun_elevation=40.0, sun_azimuth=60.0,
                         sun_radius=2.0, sun_radiance=500.0, sky_radiance=1.0)
        write_envmap(path, img)
    return path


def _texture_asset(assets_dir, name: str, make) -> str:
    """A bitmap texture written once into ``assets_dir`` (atomically) from ``make()``: ``.pfm`` (linear
    float RGB, through ``mi.Bitmap``).  Not OpenEXR: Mitsuba 3.9.1 deadlocks loading an OpenEXR bitmap
    with the one Dr.Jit thread the harness loads scenes with, and more threads cost reproducibility
    (:mod:`.sources`)."""
    path = Path(assets_dir) / name
    if not path.exists():
        from ..io import write_rgb_image
        write_rgb_image(path, make())
    return str(path)


def _checker_light():
    """64x64 radiance texture of the textured light: a 4x4 checker of tinted squares, up to 8."""
    import numpy as np
    t = (np.arange(64) + 0.5) / 64
    x, y = np.meshgrid(t, t)
    c = (np.floor(x * 4) + np.floor(y * 4)) % 2
    return 8.0 * np.stack([0.2 + 0.8 * c * (0.6 + 0.4 * x), 0.2 + 0.8 * c, 0.2 + 0.8 * c * (1 - 0.5 * y)], -1)


def _wood_grain():
    """256x256 wood-grain albedo: rings around an off-centre axis, perturbed by two sines."""
    import numpy as np
    t = (np.arange(256) + 0.5) / 256
    x, y = np.meshgrid(t, t)
    r = np.sqrt((x - 0.3) ** 2 * 4 + (y - 0.6) ** 2) * 40 + 3 * np.sin(x * 17) + 2 * np.sin(y * 23)
    v = 0.5 + 0.5 * np.sin(r)
    return np.stack([0.35 + 0.3 * v, 0.2 + 0.2 * v, 0.1 + 0.08 * v], -1)


# --------------------------------------------------------------------------------------------------
# scenes

def _film(size: int) -> dict:
    return {"type": "hdrfilm", "width": size, "height": size, "rfilter": {"type": "box"},
            "pixel_format": "rgb", "component_format": "float32"}


def _perspective(mi, size, origin, target, fov, **extra) -> dict:
    d = {"type": "perspective", "fov": fov, "fov_axis": "x",
         "to_world": mi.ScalarTransform4f().look_at(origin=origin, target=target, up=[0, 1, 0]),
         "film": _film(size)}
    d.update(extra)
    return d


def _cornell(mi, size: int, assets_dir) -> dict:
    d = mi.cornell_box()
    sensor = d["sensor"]
    sensor["film"] = _film(size)
    sensor.pop("sampler", None)
    d["integrator"] = {"type": "path", "max_depth": 8}
    return d


def _envmap(mi, size: int, assets_dir) -> dict:
    T = mi.ScalarTransform4f
    return {
        "type": "scene",
        "integrator": {"type": "direct", "emitter_samples": 1, "bsdf_samples": 1},
        "sensor": _perspective(mi, size, [0, 1.6, 5.0], [0, 0.6, 0], 38),
        "sky": {"type": "envmap", "filename": str(envmap_path(assets_dir)), "scale": 1.0},
        "ground": {"type": "rectangle", "to_world": T().rotate([1, 0, 0], -90).scale(8),
                   "bsdf": {"type": "diffuse", "reflectance": {"type": "rgb", "value": [0.45, 0.45, 0.42]}}},
        "diffuse_ball": {"type": "sphere", "center": [-0.85, 0.7, 0], "radius": 0.7,
                         "bsdf": {"type": "diffuse", "reflectance": {"type": "rgb", "value": [0.7, 0.25, 0.15]}}},
        "glossy_ball": {"type": "sphere", "center": [0.85, 0.7, 0], "radius": 0.7,
                        "bsdf": {"type": "roughconductor", "material": "Au", "distribution": "ggx",
                                 "alpha": 0.15}},
    }


def _dof_motion(mi, size: int, assets_dir) -> dict:
    register_plugins()
    T = mi.ScalarTransform4f
    white = {"type": "diffuse", "reflectance": {"type": "rgb", "value": [0.75, 0.75, 0.75]}}
    d = {
        "type": "scene",
        "integrator": {"type": "direct", "emitter_samples": 1, "bsdf_samples": 0},
        "sensor": {"type": "thinlens", "fov": 40, "fov_axis": "x", "aperture_radius": 0.06,
                   "focus_distance": 5.0, "shutter_open": 0.0, "shutter_close": 1.0,
                   "to_world": T().look_at(origin=[0, 0, 5], target=[0, 0, 0], up=[0, 1, 0]),
                   "film": _film(size)},
        "wall": {"type": "rectangle", "to_world": T().translate([0, 0, -1.5]).scale(3.0),
                 "bsdf": {"type": "diffuse", "reflectance": {"type": "moving_stripes", "freq": 8.0,
                                                              "speed": 0.06}}},
        "light": {"type": "sphere", "center": [1.5, 2.5, 3.0], "radius": 0.4,
                  "emitter": {"type": "area", "radiance": {"type": "rgb", "value": [60.0, 55.0, 50.0]}}},
        "sky": {"type": "constant", "radiance": {"type": "rgb", "value": [0.08, 0.09, 0.1]}},
    }
    # thin vertical cylinders at three depths: in focus (z = 0), in front (z = 2.5), behind (z = -1)
    for i, (x, z, r) in enumerate([(-1.2, 0.0, 0.02), (-0.6, 0.0, 0.03), (0.0, 0.0, 0.012),
                                   (0.35, 2.5, 0.03), (1.0, 0.0, 0.02), (-0.3, 2.5, 0.02),
                                   (1.4, -1.0, 0.04), (-1.5, -1.0, 0.03)]):
        d[f"wire{i}"] = {"type": "cylinder", "p0": [x, -1.5, z], "p1": [x + 0.2, 1.5, z], "radius": r,
                         "bsdf": white}
    # a thin horizontal wire in focus
    d["wire_h"] = {"type": "cylinder", "p0": [-2, 0.4, 0.2], "p1": [2, 0.55, 0.2], "radius": 0.015,
                   "bsdf": white}
    return d


def _soft_shadow(mi, size: int, assets_dir) -> dict:
    T = mi.ScalarTransform4f
    return {
        "type": "scene",
        "integrator": {"type": "direct", "emitter_samples": 1, "bsdf_samples": 0},
        "sensor": _perspective(mi, size, [0, 3.0, 3.0], [0, 0, -0.4], 45),
        "plane": {"type": "rectangle", "to_world": T().rotate([1, 0, 0], -90).scale(6),
                  "bsdf": {"type": "diffuse", "reflectance": {
                      "type": "checkerboard", "color0": {"type": "rgb", "value": [0.15, 0.15, 0.15]},
                      "color1": {"type": "rgb", "value": [0.8, 0.8, 0.8]},
                      "to_uv": mi.ScalarTransform3f().scale([6, 6])}}},
        "occluder": {"type": "sphere", "center": [0.1, 0.6, 0.1], "radius": 0.45,
                     "bsdf": {"type": "diffuse", "reflectance": {"type": "rgb", "value": [0.6, 0.6, 0.65]}}},
        "light": {"type": "sphere", "center": [-1.8, 1.8, 0.8], "radius": 0.5,
                  "emitter": {"type": "area", "radiance": {"type": "rgb", "value": [12.0, 11.2, 10.4]}}},
    }


def _rgb(*v) -> dict:
    return {"type": "rgb", "value": list(v)}


def _diffuse(*v) -> dict:
    return {"type": "diffuse", "reflectance": _rgb(*v)}


def _textured_light(mi, size: int, assets_dir) -> dict:
    T = mi.ScalarTransform4f
    tex = _texture_asset(assets_dir, "checker_light_64_v1.pfm", _checker_light)
    return {
        "type": "scene",
        "integrator": {"type": "direct", "emitter_samples": 1, "bsdf_samples": 1},
        "sensor": _perspective(mi, size, [0, 1.2, 4.0], [0, 0.5, 0], 40),
        "floor": {"type": "rectangle", "to_world": T().rotate([1, 0, 0], -90).scale(4),
                  "bsdf": {"type": "roughplastic", "distribution": "ggx", "alpha": 0.25,
                           "diffuse_reflectance": _rgb(0.3, 0.35, 0.4)}},
        "copper": {"type": "sphere", "center": [-0.7, 0.5, 0], "radius": 0.5,
                   "bsdf": {"type": "roughconductor", "material": "Cu", "distribution": "ggx", "alpha": 0.08}},
        "plastic": {"type": "sphere", "center": [0.7, 0.5, 0.3], "radius": 0.5,
                    "bsdf": {"type": "roughplastic", "distribution": "beckmann", "alpha": 0.15,
                             "diffuse_reflectance": _rgb(0.7, 0.7, 0.2)}},
        "light": {"type": "rectangle",
                  "to_world": T().translate([0.3, 2.2, -0.8]).rotate([1, 0, 0], 60).scale([1.2, 0.8, 1]),
                  "emitter": {"type": "area", "radiance": {"type": "bitmap", "filename": tex}}},
    }


def _bokeh(mi, size: int, assets_dir) -> dict:
    T = mi.ScalarTransform4f
    d = {
        "type": "scene",
        "integrator": {"type": "direct", "emitter_samples": 1, "bsdf_samples": 1},
        "sensor": {"type": "thinlens", "fov": 35, "fov_axis": "x", "aperture_radius": 0.12, "focus_distance": 2.5,
                   "to_world": T().look_at(origin=[0, 0.6, 4], target=[0, 0.4, 0], up=[0, 1, 0]),
                   "film": _film(size)},
        "floor": {"type": "rectangle", "to_world": T().rotate([1, 0, 0], -90).scale(6),
                  "bsdf": {"type": "diffuse", "reflectance": {
                      "type": "checkerboard", "color0": _rgb(0.1, 0.1, 0.1), "color1": _rgb(0.7, 0.7, 0.7),
                      "to_uv": mi.ScalarTransform3f().scale([12, 12])}}},
        "cube": {"type": "cube", "to_world": T().translate([0, 0.3, 1.5]).rotate([0, 1, 0], 30).scale(0.3),
                 "bsdf": _diffuse(0.8, 0.3, 0.2)},
        "key": {"type": "sphere", "center": [2, 3, 3], "radius": 0.3,
                "emitter": {"type": "area", "radiance": _rgb(40, 40, 38)}},
    }
    for i, (x, y, z) in enumerate([(-1.2, 0.9, -3), (-0.4, 1.3, -4), (0.5, 0.8, -3.5), (1.3, 1.2, -2.5),
                                   (0.0, 0.2, -2.0), (-0.9, 0.3, 3.0), (0.7, 1.0, 3.2)]):
        d[f"dot{i}"] = {"type": "sphere", "center": [x, y, z], "radius": 0.05,
                        "emitter": {"type": "area", "radiance": _rgb(30, 20 + 5 * i, 10)}}
    return d


def _room(mi, size: int, assets_dir) -> dict:
    T = mi.ScalarTransform4f
    wood = _texture_asset(assets_dir, "wood_grain_256_v1.pfm", _wood_grain)
    white = _diffuse(0.7, 0.7, 0.7)
    return {
        "type": "scene",
        "integrator": {"type": "path", "max_depth": 7},
        "sensor": _perspective(mi, size, [0, 1.2, 2.8], [0, 0.9, 0], 60),
        "floor": {"type": "rectangle", "to_world": T().rotate([1, 0, 0], -90).scale(3),
                  "bsdf": {"type": "diffuse", "reflectance": {"type": "bitmap", "filename": wood}}},
        "ceiling": {"type": "rectangle", "to_world": T().translate([0, 2.5, 0]).rotate([1, 0, 0], 90).scale(3),
                    "bsdf": white},
        "back": {"type": "rectangle", "to_world": T().translate([0, 1.25, -1.5]).scale([3, 1.25, 1]), "bsdf": white},
        "left": {"type": "rectangle",
                 "to_world": T().translate([-1.8, 1.25, 0]).rotate([0, 1, 0], 90).scale([3, 1.25, 1]),
                 "bsdf": _diffuse(0.6, 0.2, 0.15)},
        "right": {"type": "rectangle",
                  "to_world": T().translate([1.8, 1.25, 0]).rotate([0, 1, 0], -90).scale([3, 1.25, 1]),
                  "bsdf": _diffuse(0.2, 0.4, 0.6)},
        "box": {"type": "cube", "to_world": T().translate([0.5, 0.35, -0.4]).rotate([0, 1, 0], 25).scale(0.35),
                "bsdf": white},
        "panel": {"type": "rectangle",
                  "to_world": T().translate([-0.8, 2.49, -0.5]).rotate([1, 0, 0], 90).scale(0.25),
                  "emitter": {"type": "area", "radiance": _rgb(18, 16, 13)}},
        "bulb": {"type": "sphere", "center": [1.2, 1.6, -1.0], "radius": 0.12,
                 "emitter": {"type": "area", "radiance": _rgb(30, 35, 40)}},
    }


_BUILDERS = {"cornell": _cornell, "envmap": _envmap, "dof_motion": _dof_motion, "soft_shadow": _soft_shadow,
             "textured_light": _textured_light, "bokeh": _bokeh, "room": _room}


def scene_dict(name: str, size: int, sampler: dict, assets_dir) -> dict:
    """The Mitsuba scene dict of scene ``name`` on a ``size`` x ``size`` film with ``sampler``.

    Needs an active Mitsuba variant (``vcsampler.variant()``); ``assets_dir`` receives generated
    assets (the envmap EXR).
    """
    import mitsuba as mi
    check_scene(name)
    size = check_size(size)
    if not isinstance(sampler, dict) or "type" not in sampler:
        raise ValueError(f"sampler must be a Mitsuba plugin dict with a 'type', got {sampler!r}")
    d = _BUILDERS[name](mi, size, assets_dir)
    d["sensor"]["sampler"] = dict(sampler)
    return d
