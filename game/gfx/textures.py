"""Textures made with numpy at start-up: the road surfaces (asphalt with markings and curbs,
concrete slabs, dirt, ice, boost pads with chevrons), concrete walls, the start/finish checker
and grass. Images are (H, W, 4) uint8 with x across a face (u) and y along the track (v, the
driving direction); every image tiles seamlessly in both directions."""

from __future__ import annotations

import numpy as np

from .gl import GL

SIZE = 512  # texels per layer side
ROAD_PERIOD = 12.0  # metres of road per texture repeat
WALL_PERIOD = 4.0  # metres per concrete panel
CHECKER_LENGTH = 3.0  # metres of the start/finish band along the track
LAYER_ROAD, LAYER_CONCRETE, LAYER_CHECKER = 0, 1, 2
GRASS_PERIOD = 40.0  # metres of ground per grass texture repeat

_ANISOTROPY = 0x84FE  # GL_TEXTURE_MAX_ANISOTROPY(_EXT)
_MAX_ANISOTROPY = 0x84FF


def value_noise(rng: np.random.Generator, size: int, cells: int) -> np.ndarray:
    """Smooth tileable noise in [0, 1]: a random grid of `cells` per side, cubic-interpolated."""
    grid = rng.random((cells, cells))
    t = np.arange(size) * cells / size
    i0 = np.floor(t).astype(int)
    f = t - i0
    f = f * f * (3.0 - 2.0 * f)
    i1 = (i0 + 1) % cells
    rows = grid[i0] * (1 - f)[:, None] + grid[i1] * f[:, None]
    return rows[:, i0] * (1 - f)[None, :] + rows[:, i1] * f[None, :]


def fractal_noise(rng: np.random.Generator, size: int, base: int, octaves: int) -> np.ndarray:
    out = np.zeros((size, size))
    amp, total = 1.0, 0.0
    for k in range(octaves):
        cells = min(size, base * 2**k)
        out += amp * value_noise(rng, size, cells)
        total += amp
        amp *= 0.55
    return out / total


def _box(coord: np.ndarray, lo: float, hi: float, soft: float) -> np.ndarray:
    """1 inside [lo, hi], 0 outside, with linear edges `soft` wide (anti-aliased paint)."""
    a = np.clip((coord - lo) / soft + 0.5, 0, 1)
    b = np.clip((hi - coord) / soft + 0.5, 0, 1)
    return a * b


def _rgba(rgb: np.ndarray) -> np.ndarray:
    out = np.empty(rgb.shape[:2] + (4,), dtype=np.uint8)
    out[..., :3] = np.clip(rgb * 255.0 + 0.5, 0, 255).astype(np.uint8)
    out[..., 3] = 255
    return out


def road_image(size: int = SIZE, seed: int = 1) -> np.ndarray:
    """Asphalt across the full road width u in [0, 1], ROAD_PERIOD metres along v."""
    rng = np.random.default_rng(seed)
    u = (np.arange(size) + 0.5) / size  # across
    v = (np.arange(size) + 0.5) / size * ROAD_PERIOD  # along, metres
    uu, vv = np.meshgrid(u, v)
    px = 1.0 / size  # one texel in u
    grain = fractal_noise(rng, size, 8, 6)
    speck = rng.random((size, size))
    shade = 0.25 + 0.07 * (grain - 0.5) + 0.06 * (speck > 0.93) - 0.03 * (speck < 0.05)
    wear = np.exp(-(((uu - 0.33) / 0.06) ** 2)) + np.exp(-(((uu - 0.67) / 0.06) ** 2))
    shade = shade - 0.025 * wear  # the racing line is darker with rubber
    rgb = np.repeat(shade[..., None], 3, axis=2) * np.array([1.0, 1.0, 1.06])
    paint = fractal_noise(rng, size, 16, 3)
    white = np.array([0.93, 0.93, 0.9]) * (0.82 + 0.18 * paint)[..., None]
    # Solid edge lines, a dashed centre line (3 m paint, 3 m gap), curbs 0.6 m wide.
    edge = _box(uu, 0.07, 0.085, px) + _box(uu, 0.915, 0.93, px)
    dash = _box(uu, 0.4925, 0.5075, px) * _box(np.mod(vv, 6.0), 0.0, 3.0, ROAD_PERIOD * px)
    lines = np.clip(edge + dash, 0, 1)[..., None]
    rgb = rgb * (1 - lines) + white * lines
    curb = np.clip(_box(uu, -1.0, 0.05, px) + _box(uu, 0.95, 2.0, px), 0, 1)[..., None]
    stripe = _box(np.mod(vv, 2.0), 0.0, 1.0, ROAD_PERIOD * px)[..., None]
    red = np.array([0.78, 0.08, 0.07]) * (0.9 + 0.1 * paint)[..., None]
    curb_rgb = red * stripe + white * (1 - stripe)
    kerb_edge = 1.0 - 0.35 * (_box(uu, 0.045, 0.05, px) + _box(uu, 0.95, 0.955, px))[..., None]
    rgb = rgb * (1 - curb) + curb_rgb * curb * kerb_edge
    return _rgba(rgb)


def concrete_image(size: int = SIZE, seed: int = 2) -> np.ndarray:
    """Concrete barrier panels: u across a face, WALL_PERIOD metres along v."""
    rng = np.random.default_rng(seed)
    u = (np.arange(size) + 0.5) / size
    v = (np.arange(size) + 0.5) / size
    uu, vv = np.meshgrid(u, v)
    grain = fractal_noise(rng, size, 4, 6)
    pits = rng.random((size, size))
    shade = 0.66 + 0.12 * (grain - 0.5) - 0.08 * (pits > 0.97)
    seam = _box(np.minimum(vv, 1 - vv), -1.0, 0.006, 1.0 / size)
    shade = shade * (1 - 0.45 * seam)
    edge = np.minimum(uu, 1 - uu)
    shade = shade * (0.8 + 0.2 * np.clip(edge / 0.12, 0, 1))  # darker towards face edges
    rgb = shade[..., None] * np.array([1.0, 0.99, 0.96])
    return _rgba(rgb)


def _road_grid(size: int) -> tuple[np.ndarray, np.ndarray, float]:
    """u across the road (0..1) and v along it (metres, one ROAD_PERIOD), per texel; one
    texel's width in u."""
    u = (np.arange(size) + 0.5) / size
    v = (np.arange(size) + 0.5) / size * ROAD_PERIOD
    uu, vv = np.meshgrid(u, v)
    return uu, vv, 1.0 / size


def _edge_lines(uu: np.ndarray, px: float) -> np.ndarray:
    """The solid white edge lines of a paved road (where asphalt has them), as paint cover."""
    return np.clip(_box(uu, 0.07, 0.085, px) + _box(uu, 0.915, 0.93, px), 0, 1)[..., None]


def concrete_road_image(size: int = SIZE, seed: int = 4) -> np.ndarray:
    """Pale concrete slabs: a joint across the road every 4 m and one down the middle,
    brushed grooves across, and the edge lines; no curbs."""
    rng = np.random.default_rng(seed)
    uu, vv, px = _road_grid(size)
    grain = fractal_noise(rng, size, 8, 5)
    brush = rng.random(size)[:, None]  # one groove per texel row, across the road
    shade = 0.56 + 0.08 * (grain - 0.5) + 0.03 * (brush - 0.5)
    joint = _box(np.mod(vv, 4.0), 1.98, 2.02, ROAD_PERIOD * px) + _box(uu, 0.497, 0.503, px)
    shade = shade * (1 - 0.35 * np.clip(joint, 0, 1))
    edge = np.minimum(uu, 1 - uu)
    shade = shade * (0.85 + 0.15 * np.clip(edge / 0.05, 0, 1))  # weathered towards the edges
    rgb = shade[..., None] * np.array([1.0, 0.98, 0.94])
    lines = _edge_lines(uu, px)
    return _rgba(rgb * (1 - lines) + np.array([0.95, 0.95, 0.92]) * lines)


def dirt_image(size: int = SIZE, seed: int = 5) -> np.ndarray:
    """Packed brown earth with pebbles, blotches and two darker ruts where the wheels run."""
    rng = np.random.default_rng(seed)
    uu, _, _ = _road_grid(size)
    grain = fractal_noise(rng, size, 8, 5)
    blotch = fractal_noise(rng, size, 3, 3)
    speck = rng.random((size, size))
    shade = 0.82 + 0.35 * (grain - 0.5) + 0.3 * (blotch - 0.5)
    ruts = np.exp(-(((uu - 0.33) / 0.07) ** 2)) + np.exp(-(((uu - 0.67) / 0.07) ** 2))
    shade = shade * (1 - 0.18 * ruts)
    rgb = shade[..., None] * np.array([0.50, 0.36, 0.23])
    pebble = (speck > 0.965)[..., None]
    rgb = np.where(pebble, np.array([0.66, 0.58, 0.48]) * (0.8 + 0.4 * grain)[..., None], rgb)
    return _rgba(rgb * np.where(speck < 0.03, 0.7, 1.0)[..., None])


def ice_image(size: int = SIZE, seed: int = 6) -> np.ndarray:
    """Pale blue ice with a network of cracks, glossy streaks along the track and snow
    banked at the edges."""
    rng = np.random.default_rng(seed)
    uu, _, px = _road_grid(size)
    cloud = fractal_noise(rng, size, 4, 5)
    streak = value_noise(rng, size, 64)[:1]  # varies across the road only: polished lanes
    shade = 0.9 + 0.12 * (cloud - 0.5) + 0.08 * (streak - 0.5)
    rgb = shade[..., None] * np.array([0.80, 0.90, 0.98])
    crack = np.zeros((size, size))
    for cells in (6, 11):  # iso-lines of two noise fields: a web of fine cracks
        n = value_noise(rng, size, cells)
        crack = np.maximum(crack, np.clip(1.0 - np.abs(n - 0.5) / 0.012, 0, 1))
    rgb = rgb * (1 - 0.35 * crack[..., None] * np.array([1.0, 0.75, 0.45]))
    snow = np.clip(_box(uu, -1.0, 0.05, px) + _box(uu, 0.95, 2.0, px), 0, 1)[..., None]
    return _rgba(rgb * (1 - snow) + np.array([0.97, 0.98, 1.0]) * snow)


def boost_image(size: int = SIZE, seed: int = 7) -> np.ndarray:
    """A boost pad: amber chevrons pointing the way to drive (towards +v) on a dark pad, with
    yellow and black hazard stripes along both edges."""
    rng = np.random.default_rng(seed)
    uu, vv, px = _road_grid(size)
    grain = fractal_noise(rng, size, 8, 4)
    rgb = (0.16 + 0.05 * (grain - 0.5))[..., None] * np.array([0.8, 0.85, 1.1])
    soft = ROAD_PERIOD * px
    # The arms trail 1.5 m behind the tip at the road's middle: 4 chevrons per texture repeat.
    phase = np.mod(vv + 3.0 * np.abs(uu - 0.5), 3.0)
    chevron = (_box(phase, 0.4, 1.4, soft) * _box(uu, 0.12, 0.88, px))[..., None]
    amber = np.array([1.0, 0.72, 0.08]) * (0.85 + 0.3 * (grain - 0.5))[..., None]
    rgb = rgb * (1 - chevron) + amber * chevron
    edge = np.clip(_box(uu, -1.0, 0.06, px) + _box(uu, 0.94, 2.0, px), 0, 1)[..., None]
    hazard = _box(np.mod(vv + 8.0 * uu, 1.0), 0.25, 0.75, soft)[..., None]
    stripes = np.array([0.95, 0.8, 0.1]) * hazard + np.array([0.05, 0.05, 0.05]) * (1 - hazard)
    return _rgba(rgb * (1 - edge) + stripes * edge)


SURFACE_IMAGES = {"concrete": concrete_road_image, "dirt": dirt_image, "ice": ice_image,
                  "boost": boost_image}  # fmt: skip
# The texture layer of each road surface (gforce.track.model.SURFACES): asphalt is LAYER_ROAD,
# the others follow the checker, so a version-1 track samples exactly the layers it always did.
SURFACE_LAYERS = {"asphalt": LAYER_ROAD} | {name: LAYER_CHECKER + 1 + i
                                            for i, name in enumerate(SURFACE_IMAGES)}  # fmt: skip


def checker_image(size: int = SIZE, cols: int = 16, rows: int = 4) -> np.ndarray:
    """The start/finish band: `cols` squares across the road, `rows` along it."""
    i = (np.arange(size) * cols // size)[None, :]
    j = (np.arange(size) * rows // size)[:, None]
    black = (i + j) % 2 == 0
    rgb = np.where(black[..., None], 0.06, 0.93) * np.ones(3)
    return _rgba(rgb)


def grass_image(size: int = 256, seed: int = 3) -> np.ndarray:
    """Mown grass: two tones in a 2 x 2 checker of stripes per tile, with noise."""
    rng = np.random.default_rng(seed)
    i = (np.arange(size) * 2 // size)[None, :]
    j = (np.arange(size) * 2 // size)[:, None]
    mow = ((i + j) % 2).astype(float)
    noise = fractal_noise(rng, size, 4, 6)
    blades = rng.random((size, size))
    g = 0.84 + 0.045 * mow + 0.25 * (noise - 0.5) + 0.06 * (blades - 0.5)
    rgb = g[..., None] * np.array([0.30, 0.50, 0.20])
    return _rgba(rgb)


def _filtering(target, anisotropy: float, trilinear: bool) -> None:
    min_filter = GL.GL_LINEAR_MIPMAP_LINEAR if trilinear else GL.GL_LINEAR_MIPMAP_NEAREST
    GL.glTexParameteri(target, GL.GL_TEXTURE_MIN_FILTER, min_filter)
    GL.glTexParameteri(target, GL.GL_TEXTURE_MAG_FILTER, GL.GL_LINEAR)
    GL.glTexParameteri(target, GL.GL_TEXTURE_WRAP_S, GL.GL_REPEAT)
    GL.glTexParameteri(target, GL.GL_TEXTURE_WRAP_T, GL.GL_REPEAT)
    if anisotropy > 1.0:
        GL.glTexParameterf(target, _ANISOTROPY, anisotropy)
    GL.glGenerateMipmap(target)


def max_anisotropy() -> float:
    """The driver's limit, or 1 without the extension."""
    count = GL.glGetIntegerv(GL.GL_NUM_EXTENSIONS)
    names = {GL.glGetStringi(GL.GL_EXTENSIONS, i) for i in range(int(count))}
    if names & {b"GL_EXT_texture_filter_anisotropic", b"GL_ARB_texture_filter_anisotropic"}:
        return float(GL.glGetFloatv(_MAX_ANISOTROPY))
    return 1.0


def texture_array(layers: list[np.ndarray], anisotropy: float = 1.0, trilinear=True) -> int:
    h, w = layers[0].shape[:2]
    tex = GL.glGenTextures(1)
    GL.glBindTexture(GL.GL_TEXTURE_2D_ARRAY, tex)
    data = np.ascontiguousarray(np.stack(layers))
    GL.glTexImage3D(GL.GL_TEXTURE_2D_ARRAY, 0, GL.GL_RGBA8, w, h, len(layers), 0, GL.GL_RGBA,
                    GL.GL_UNSIGNED_BYTE, data)  # fmt: skip
    _filtering(GL.GL_TEXTURE_2D_ARRAY, anisotropy, trilinear)
    return tex


def texture_2d(image: np.ndarray, anisotropy: float = 1.0, mipmaps: bool = True,
               wrap: bool = True, trilinear: bool = True) -> int:  # fmt: skip
    h, w = image.shape[:2]
    tex = GL.glGenTextures(1)
    GL.glBindTexture(GL.GL_TEXTURE_2D, tex)
    GL.glPixelStorei(GL.GL_UNPACK_ALIGNMENT, 1)
    GL.glTexImage2D(GL.GL_TEXTURE_2D, 0, GL.GL_RGBA8, w, h, 0, GL.GL_RGBA, GL.GL_UNSIGNED_BYTE,
                    np.ascontiguousarray(image))  # fmt: skip
    if mipmaps:
        _filtering(GL.GL_TEXTURE_2D, anisotropy, trilinear)
    else:
        GL.glTexParameteri(GL.GL_TEXTURE_2D, GL.GL_TEXTURE_MIN_FILTER, GL.GL_LINEAR)
        GL.glTexParameteri(GL.GL_TEXTURE_2D, GL.GL_TEXTURE_MAG_FILTER, GL.GL_LINEAR)
    mode = GL.GL_REPEAT if wrap else GL.GL_CLAMP_TO_EDGE
    GL.glTexParameteri(GL.GL_TEXTURE_2D, GL.GL_TEXTURE_WRAP_S, mode)
    GL.glTexParameteri(GL.GL_TEXTURE_2D, GL.GL_TEXTURE_WRAP_T, mode)
    return tex


IMAGES_VERSION = 1  # bump when an image function changes: cached copies are then made again


def cached_image(name: str, make) -> np.ndarray:
    """`make()`'s image, kept in the user's cache folder: the procedural textures take about
    0.3 s of numpy to make, every launch. A missing or damaged copy is made again; a cache
    that cannot be written only costs the time."""
    import io

    from gforce import files

    path = files.user_cache_dir() / "textures" / f"{name}-v{IMAGES_VERSION}-{SIZE}.npy"
    try:
        image = np.load(io.BytesIO(files.read_regular(path, 64 << 20)), allow_pickle=False)
        if image.dtype == np.uint8 and image.ndim == 3 and image.shape[2] == 4:
            return image
    except (OSError, ValueError):
        pass
    image = make()
    buffer = io.BytesIO()
    np.save(buffer, image, allow_pickle=False)
    try:
        files.write_atomic(path, buffer.getvalue())
    except OSError:
        pass
    return image


class Textures:
    """The track's texture array (asphalt, concrete walls, checker, then the other road
    surfaces at SURFACE_LAYERS) and the grass, on the GPU.

    On a GPU: trilinear and anisotropic filtering. On a software renderer anisotropic
    filtering alone costs more than the frame budget and trilinear about half again as much
    as one mip level, so there textures use the nearest mip level, bilinearly filtered.
    """

    def __init__(self, software: bool):
        aniso = 1.0 if software else min(8.0, max_anisotropy())
        tri = not software
        layers = [cached_image("road", road_image), cached_image("concrete", concrete_image),
                  checker_image()]  # fmt: skip
        layers += [cached_image(f"road_{name}", make) for name, make in SURFACE_IMAGES.items()]
        self.track = texture_array(layers, aniso, tri)
        self.grass = texture_2d(cached_image("grass", grass_image), aniso, trilinear=tri)
        self.white = texture_2d(np.full((1, 1, 4), 255, np.uint8), mipmaps=False)

    def delete(self) -> None:
        GL.glDeleteTextures(3, [self.track, self.grass, self.white])
