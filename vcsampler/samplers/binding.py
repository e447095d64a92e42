"""Which pixel a sampler lane belongs to: the film binding shared by the screen-space samplers.

Mitsuba does not tell a sampler the film size, yet a screen-space sampler must know the pixel of
every sample.  A :class:`FilmGrid` records the grid of pixels Mitsuba iterates over -- the film's
crop size, plus twice the reconstruction filter's border when ``sample_border`` is set -- and the
absolute film coordinate of its first pixel (crop offset minus that border), so that a crop of a
film gets the same per-pixel sample values as the full render.

Wavefront variants (``llvm_*``, ``cuda_*``; Mitsuba 3.9 ``SamplingIntegrator::render`` and
``mi.ad.common.ADIntegrator.prepare``): the sampler is seeded once with
``wavefront_size = width * height * spp_per_pass``; lane ``i`` is pixel ``i // spp_per_pass`` in
row-major order over the grid and sample ``k * spp_per_pass + i % spp_per_pass`` in pass ``k``
(:func:`lane_layout`).

Scalar variants (``SamplingIntegrator::render_block``): a sampler is seeded per pixel with
``v = S * width * height + block_id * B**2 + i``, where ``S`` is the render seed, ``B`` the block size
(the integrator's ``block_size``, or 32 halved until there are at least as many blocks as
Mitsuba's threads, ``dr.thread_count() + 1``), ``block_id`` the
index of the block along Mitsuba's spiral (plus ``pass * block_count`` in multi-pass renders) and
``i`` the Morton index of the pixel inside the block; ``advance()`` moves to the next sample of that
pixel.  :func:`decode_scalar_seed` inverts this: exactly when the film is a multiple of the block
size, else for ``S = 0`` (the default of ``mi.render``), raising for a seed value that names no block.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

from .hashing import morton_decode2

#: Mitsuba's MI_BLOCK_SIZE
DEFAULT_BLOCK_SIZE = 32


class UnboundSamplerError(RuntimeError):
    """A screen-space sampler was seeded without knowing the film it renders."""


@dataclass(frozen=True)
class FilmGrid:
    """The pixel grid Mitsuba iterates over, and its origin in absolute film pixel coordinates.

    ``width x height`` is the crop size (+ 2 * filter border with ``sample_border``); lane pixel
    ``(x, y)`` of the grid is film pixel ``(origin_x + x, origin_y + y)``.
    """
    width: int
    height: int
    origin_x: int = 0
    origin_y: int = 0

    def __post_init__(self):
        for name in ("width", "height"):
            v = getattr(self, name)
            if not isinstance(v, int) or isinstance(v, bool) or v < 1:
                raise ValueError(f"film {name} must be an integer >= 1, got {v!r}")
        for name in ("origin_x", "origin_y"):
            if not isinstance(getattr(self, name), int):
                raise ValueError(f"film {name} must be an integer, got {getattr(self, name)!r}")

    @property
    def pixel_count(self) -> int:
        return self.width * self.height


def film_grid(film) -> FilmGrid:
    """The :class:`FilmGrid` of a Mitsuba film (crop size, border when ``sample_border``, crop offset)."""
    size = film.crop_size()
    offset = film.crop_offset()
    w, h = int(size[0]), int(size[1])
    ox, oy = int(offset[0]), int(offset[1])
    if film.sample_border():
        b = int(film.rfilter().border_size())
        w, h, ox, oy = w + 2 * b, h + 2 * b, ox - b, oy - b
    return FilmGrid(w, h, ox, oy)


def particle_grid(film) -> FilmGrid:
    """The lane grid of a particle tracer (Mitsuba's ``ptracer``, an ``AdjointIntegrator``): it seeds the
    sampler with ``film.size() * spp`` lanes whatever the crop and border, and its lanes are light paths
    that splat anywhere on the film, not pixels -- the grid only numbers them, ``spp`` lanes per cell."""
    size = film.size()
    return FilmGrid(int(size[0]), int(size[1]), 0, 0)


def lane_layout(grid: FilmGrid, wavefront_size: int, sample_count: int) -> int:
    """``spp_per_pass`` of a wavefront of ``wavefront_size`` lanes over ``grid``; raises when it does not fit.

    A wavefront that is not a whole number of samples per pixel, or whose samples per pass do not
    divide ``sample_count``, cannot come from a render of this film: the binding is wrong.
    """
    if wavefront_size % grid.pixel_count != 0:
        raise UnboundSamplerError(
            f"the sampler is bound to a {grid.width}x{grid.height} pixel grid, but was seeded with "
            f"wavefront_size={wavefront_size}, not a multiple of {grid.pixel_count}: the film binding is "
            f"wrong (load the scene with vcsampler.load_file/load_dict, or call vcsampler.bind(scene))")
    spp_per_pass = wavefront_size // grid.pixel_count
    if sample_count % spp_per_pass != 0:
        raise UnboundSamplerError(
            f"wavefront_size={wavefront_size} gives {spp_per_pass} samples per pixel and pass over the bound "
            f"{grid.width}x{grid.height} grid, which does not divide sample_count={sample_count}")
    return spp_per_pass


# ---- scalar variants ------------------------------------------------------------------------------

def rounded_block_size(block_size: int) -> int:
    """The block size Mitsuba renders with when an integrator sets ``block_size``: rounded up to a power of
    two (``SamplingIntegrator``: "Setting block size from 3 to next higher power of two: 4")."""
    b = int(block_size)
    if b < 1:
        raise ValueError(f"block_size must be an integer >= 1, got {block_size!r}")
    return 1 << (b - 1).bit_length()


def auto_block_size(width: int, height: int, threads: int) -> int:
    """Mitsuba's block size when the integrator sets none: 32, halved until every thread has a block."""
    b = DEFAULT_BLOCK_SIZE
    while b > 1 and ((width + b - 1) // b) * ((height + b - 1) // b) < threads:
        b //= 2
    return b


def tiling_block_size(width: int, height: int, block_size: int = DEFAULT_BLOCK_SIZE) -> int:
    """The largest power of two ``<= block_size`` that divides both ``width`` and ``height``: the blocks of a
    scalar render then tile the film, which multi-seed and multi-pass scalar renders with the screen-space
    samplers need (:func:`decode_scalar_seed`)."""
    b = 1
    while b * 2 <= block_size and width % (b * 2) == 0 and height % (b * 2) == 0:
        b *= 2
    return b


@lru_cache(maxsize=64)
def spiral_blocks(width: int, height: int, block_size: int) -> tuple[tuple[int, int], ...]:
    """Block positions (in blocks) in the order of Mitsuba's ``Spiral`` (Adam Arbree's spiral).

    Starts at the middle block ``(bx // 2, by // 2)``, goes right, down, left, up with run lengths
    1, 1, 2, 2, 3, 3, ..., skipping positions outside the block grid.
    """
    bx, by = (width + block_size - 1) // block_size, (height + block_size - 1) // block_size
    total = bx * by
    x, y = bx // 2, by // 2
    direction, steps_left, run = 0, 1, 1
    out = [(x, y)]
    while len(out) < total:
        while True:
            if direction == 0:
                x += 1
            elif direction == 1:
                y += 1
            elif direction == 2:
                x -= 1
            else:
                y -= 1
            steps_left -= 1
            if steps_left == 0:
                direction = (direction + 1) % 4
                if direction in (0, 2):
                    run += 1
                steps_left = run
            if 0 <= x < bx and 0 <= y < by:
                break
        out.append((x, y))
    return tuple(out)


def decode_scalar_seed(v: int, grid: FilmGrid, block_size: int) -> tuple[int, int, int] | None:
    """Grid pixel ``(x, y)`` and render seed ``S`` of a per-pixel seed value of a scalar render.

    ``v = S * W * H + block_id * B**2 + i``.  When the blocks tile the grid exactly (``W`` and ``H``
    multiples of ``B``), ``S`` and the rest are recovered exactly (a multi-pass render's later passes
    then read as render seeds ``S + 1, ...``: fresh, independent samples of the right pixels).
    Otherwise the blocks cover more than ``W * H`` pixels and ``S`` is ambiguous: ``S = 0`` is assumed
    and a value past the last block raises :class:`UnboundSamplerError`.  Returns ``None`` for a
    Morton index past the edge of a partial block (Mitsuba seeds those pixels too, then skips them
    without drawing a sample).
    """
    b2 = block_size * block_size
    blocks = spiral_blocks(grid.width, grid.height, block_size)
    v = int(v)
    render_seed = 0
    if len(blocks) * b2 == grid.pixel_count:
        render_seed, v = divmod(v, grid.pixel_count)
    block_id, i = divmod(v, b2)
    if block_id >= len(blocks):
        raise UnboundSamplerError(
            f"scalar variant: seed value {v} names no pixel of the bound {grid.width}x{grid.height} grid "
            f"with block size {block_size}; when the film is not a multiple of the block size, the "
            f"screen-space samplers support single-pass scalar renders with render seed 0 only (change "
            f"the sampler's 'seed' property instead, or set the integrator's block_size)")
    bx, by = blocks[block_id]
    mx, my = morton_decode2(i)  # i < block_size**2 <= 2**32
    x, y = bx * block_size + mx, by * block_size + my
    if x >= grid.width or y >= grid.height:
        return None
    return x, y, render_seed
