"""Built-in ShapeNet-like models of the ObMan categories, written in the ShapeNetCore.v2 layout.

    <root>/<synset>/<model_id>/models/model_normalized.obj  (+ model_normalized.mtl, .json)
    <root>/<synset>/<model_id>/images/texture<k>.jpg

Like ShapeNetCore.v2, models are Y-up, centred on their bounding box and scaled so that its
diagonal is 1. Each model's shape, proportions, colours and textures come from parameters drawn
from `stage_rng(seed, "objects.procedural", category, index)`, and each carries the defects real
ShapeNet files have: several separate, interpenetrating parts; open boundaries (zero-thickness
labels and decals, cracks, small holes); internal faces; duplicate faces; inconsistent winding.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from PIL import Image

from obman_gen.objects.objfile import Material, TexturedPart, write_mtl, write_obj
from obman_gen.objects.shapes import loft, open_band, revolve, rotation_x, rounded_box, sheet, transformed
from obman_gen.objects.synsets import PRIMITIVES, class_folder
from obman_gen.seeds import stage_rng

GENERATOR_VERSION = 2
TEXTURE_SIZE = 256


@dataclass
class Model:
    parts: list[TexturedPart]
    materials: list[Material]
    textures: dict[str, np.ndarray]   # file name in images/ -> RGB uint8 image

    def soup(self) -> tuple[np.ndarray, np.ndarray]:
        """All parts as one triangle soup (vertices, faces), as the OBJ file holds them."""
        offsets = np.cumsum([0] + [len(p.vertices) for p in self.parts[:-1]])
        return (np.concatenate([p.vertices for p in self.parts]),
                np.concatenate([p.faces + o for p, o in zip(self.parts, offsets)]))


# ---------------------------------------------------------------- textures

def _noise(rng, size, scale):
    small = rng.random((size // scale + 2, size // scale + 2))
    img = np.asarray(Image.fromarray((small * 255).astype(np.uint8)).resize((size, size), Image.BICUBIC))
    return img.astype(float) / 255


def _label_texture(rng, size=TEXTURE_SIZE):
    base = rng.random(3) * 0.8 + 0.1
    img = np.ones((size, size, 3)) * base
    for _ in range(rng.integers(2, 6)):                       # stripes around the label
        y0 = rng.integers(0, size - 8)
        img[y0:y0 + rng.integers(4, 40)] = rng.random(3)
    for _ in range(rng.integers(6, 20)):                      # "text" blocks
        y, x = rng.integers(0, size - 12), rng.integers(0, size - 40)
        img[y:y + rng.integers(3, 10), x:x + rng.integers(10, 60)] = rng.random() * 0.3
    img *= 0.9 + 0.1 * _noise(rng, size, 8)[..., None]
    return img


def _wood_texture(rng, size=TEXTURE_SIZE):
    y, x = np.mgrid[0:size, 0:size] / size
    rings = np.sin((x * rng.uniform(10, 30) + 4 * _noise(rng, size, 32)) * np.pi) * 0.5 + 0.5
    dark, light = np.array([0.35, 0.2, 0.1]), np.array([0.65, 0.45, 0.25])
    return dark + (light - dark) * rings[..., None]


def _metal_texture(rng, size=TEXTURE_SIZE):
    streaks = np.repeat(rng.random((size, 1)), size, axis=1)
    v = 0.55 + 0.25 * streaks * 0.5 + 0.2 * _noise(rng, size, 16)
    return np.repeat(v[..., None], 3, axis=2) * (0.9 + 0.1 * rng.random(3))


def _screen_texture(rng, size=TEXTURE_SIZE):
    y = np.mgrid[0:size, 0:size][0] / size
    img = (0.05 + 0.25 * y)[..., None] * np.array([0.3, 0.4, 1.0])
    n = rng.integers(3, 6)
    cell = size // (n + 1)
    for i in range(n):
        for j in range(n + 1):
            y0, x0 = cell // 2 + j * cell * 0.9, cell // 2 + i * cell
            img[int(y0):int(y0) + cell // 2, int(x0):int(x0) + cell // 2] = rng.random(3)
    return img


def _plastic_texture(rng, size=TEXTURE_SIZE):
    return (rng.random(3) * 0.8 + 0.1) * (0.92 + 0.08 * _noise(rng, size, 4))[..., None]


def _colour(rng, lo=0.1, hi=0.9):
    return tuple(float(c) for c in rng.uniform(lo, hi, 3))


# ---------------------------------------------------------------- categories
# Each builder works in metres at a real-world size; the writer normalises the model afterwards.
# It returns the model and an "internal" part lying strictly inside its solid (for the defects).

def _profile(points, n):
    """Smooth profile through control points (radius, height) resampled to n stations."""
    pts = np.asarray(points, float)
    t = np.linspace(0, 1, len(pts))
    ts = np.linspace(0, 1, n)
    return np.interp(ts, t, pts[:, 0]), np.interp(ts, t, pts[:, 1])


def _textured(name, kind, rng, textures, index):
    file = f"texture{index}.jpg"
    textures[file] = {"label": _label_texture, "wood": _wood_texture, "metal": _metal_texture,
                      "screen": _screen_texture, "plastic": _plastic_texture}[kind](rng)
    return Material(name, (0.8, 0.8, 0.8), f"../images/{file}")


def _bottle(rng):
    H, R = rng.uniform(0.18, 0.30), rng.uniform(0.03, 0.045)
    rn = R * rng.uniform(0.3, 0.45)
    sh = rng.uniform(0.5, 0.72)
    waist = rng.uniform(0.85, 1.0)
    seg = int(rng.integers(32, 72))
    r, y = _profile([(0.85 * R, 0), (R, 0.02 * H), (R * waist, 0.3 * H), (R, sh * H),
                     (0.75 * R, (sh + 0.12) * H), (rn, (sh + 0.25) * H), (rn, 0.94 * H),
                     (rn * 1.08, 0.95 * H)], int(rng.integers(20, 40)))
    tex = {}
    mats = [Material("glass", _colour(rng, 0.2, 0.9), specular=0.8, shininess=90),
            Material("cap", _colour(rng)), _textured("label", "label", rng, tex, 0)]
    parts = [revolve(r, y, seg, "glass"),
             revolve([rn * 1.15, rn * 1.15], [0.9 * H, H], seg, "cap"),        # overlaps the neck
             open_band(R * 1.004, 0.15 * H, rng.uniform(0.4, 0.5) * H, seg, "label")]
    internal = revolve([0.4 * R, 0.4 * R], [0.2 * H, 0.4 * H], 16, "glass")
    return Model(parts, mats, tex), internal


def _can(rng):
    H, R = rng.uniform(0.10, 0.16), rng.uniform(0.026, 0.04)
    seg = int(rng.integers(40, 80))
    r, y = _profile([(0.8 * R, 0), (R, 0.06 * H), (R, 0.9 * H), (0.86 * R, 0.98 * H),
                     (0.88 * R, H)], int(rng.integers(12, 24)))
    tex = {}
    mats = [_textured("print", "label", rng, tex, 0), Material("lid", (0.75, 0.75, 0.78), specular=0.7),
            Material("tab", (0.7, 0.7, 0.72), specular=0.7)]
    parts = [revolve(r, y, seg, "print"),
             revolve([0.84 * R, 0.84 * R], [0.95 * H, 0.99 * H], seg, "lid"),
             rounded_box((0.35 * R, 0.003, 0.2 * R), 0.001, "tab", centre=(0.3 * R, 0.995 * H, 0))]
    internal = revolve([0.5 * R, 0.5 * R], [0.3 * H, 0.6 * H], 16, "print")
    return Model(parts, mats, tex), internal


def _jar(rng):
    H, R = rng.uniform(0.08, 0.18), rng.uniform(0.035, 0.06)
    rneck = R * rng.uniform(0.7, 0.9)
    seg = int(rng.integers(40, 72))
    r, y = _profile([(0.9 * R, 0), (R, 0.05 * H), (R, 0.75 * H), (0.95 * R, 0.82 * H),
                     (rneck, 0.88 * H), (rneck, 0.96 * H)], int(rng.integers(16, 30)))
    tex = {}
    mats = [Material("glass", _colour(rng, 0.3, 0.9), specular=0.8), Material("lid", _colour(rng)),
            _textured("label", "label", rng, tex, 0)]
    lid_h = rng.uniform(0.1, 0.18) * H
    parts = [revolve(r, y, seg, "glass"),
             revolve([rneck * 1.06, rneck * 1.08, rneck * 1.08, rneck * 1.02],
                     [0.9 * H, 0.9 * H + 0.2 * lid_h, 0.9 * H + lid_h, 0.9 * H + 1.05 * lid_h], seg, "lid"),
             open_band(R * 1.004, 0.2 * H, 0.6 * H, seg, "label")]
    if rng.random() < 0.5:                                   # a knob on the lid
        parts.append(revolve([0.2 * R, 0.2 * R], [0.9 * H + lid_h * 0.9, 0.9 * H + lid_h * 1.5], 24, "lid"))
    internal = revolve([0.5 * R, 0.5 * R], [0.2 * H, 0.5 * H], 16, "glass")
    return Model(parts, mats, tex), internal


def _vessel_profile(rng, R, H, foot, wall, base, n):
    """Closed profile of a double-walled vessel: outer wall up, rounded rim, inner wall down."""
    t = np.linspace(0, 1, n)
    p = rng.uniform(0.5, 1.5)
    outer_r = foot + (R - foot) * t ** p
    outer_y = H * t
    inner_r = np.maximum(outer_r - wall, 0.002)[::-1]
    inner_y = np.maximum(outer_y, base)[::-1]
    keep = inner_y > base
    inner_r, inner_y = np.append(inner_r[keep], inner_r[keep][-1] * 0.98), np.append(inner_y[keep], base)
    rim = np.array([R - 0.5 * wall])
    return (np.concatenate([outer_r, rim, inner_r]),
            np.concatenate([outer_y, [H + 0.4 * wall], inner_y]))


def _bowl(rng):
    D, seg = rng.uniform(0.12, 0.22), int(rng.integers(48, 96))
    R = D / 2
    H = R * rng.uniform(0.35, 0.6)
    wall = rng.uniform(0.004, 0.007)
    r, y = _vessel_profile(rng, R, H, R * rng.uniform(0.35, 0.55), wall, rng.uniform(0.008, 0.012),
                           int(rng.integers(12, 24)))
    tex = {}
    mats = [_textured("glaze", "plastic", rng, tex, 0)]
    foot_r = r[0]
    parts = [revolve(r, y, seg, "glaze"),
             revolve([foot_r * 0.95, foot_r * 0.98], [-0.004, 0.002], seg, "glaze")]  # foot ring
    internal = sheet((-0.3 * foot_r, 0.004, -0.3 * foot_r), (0.6 * foot_r, 0, 0), (0, 0, 0.6 * foot_r), "glaze", 2)
    return Model(parts, mats, tex), internal


def _mug(rng):
    R, H = rng.uniform(0.035, 0.05), rng.uniform(0.08, 0.12)
    wall, seg = rng.uniform(0.003, 0.005), int(rng.integers(48, 96))
    r, y = _vessel_profile(rng, R, H, R * rng.uniform(0.85, 1.0), wall, rng.uniform(0.007, 0.01),
                           int(rng.integers(10, 20)))
    tex = {}
    mats = [_textured("ceramic", "label" if rng.random() < 0.5 else "plastic", rng, tex, 0),
            Material("handle", _colour(rng))]
    # Handle: a C-shaped tube whose capped ends sit inside the wall.
    n = int(rng.integers(16, 32))
    s = np.linspace(0, 1, n)
    reach, half_h = rng.uniform(0.025, 0.04), H * rng.uniform(0.25, 0.35)
    yc = H * rng.uniform(0.45, 0.55)
    path = np.stack([R - 0.5 * wall + reach * np.sin(np.pi * s), yc + half_h * np.cos(np.pi * s),
                     np.zeros(n)], 1)
    tangent = np.gradient(path, axis=0)
    tangent /= np.linalg.norm(tangent, axis=1, keepdims=True)
    side = np.array([0.0, 0.0, 1.0])
    normal = np.cross(side, tangent)
    a, b = rng.uniform(0.004, 0.007), rng.uniform(0.006, 0.01)
    ang = 2 * np.pi * np.arange(16) / 16
    rings = (path[:, None] + a * np.cos(ang)[None, :, None] * normal[:, None]
             + b * np.sin(ang)[None, :, None] * side[None, None])
    parts = [revolve(r, y, seg, "ceramic"), loft(rings, "handle")]
    internal = sheet((-0.3 * R, 0.003, -0.3 * R), (0.6 * R, 0, 0), (0, 0, 0.6 * R), "ceramic", 2)
    return Model(parts, mats, tex), internal


def _knife(rng):
    L = rng.uniform(0.2, 0.32)
    Lb, hb = L * rng.uniform(0.55, 0.65), L * rng.uniform(0.08, 0.14)
    t_spine = L * rng.uniform(0.008, 0.012)
    n_x, n_w = int(rng.integers(20, 40)), 6
    x = np.linspace(0, Lb, n_x)
    u = x / Lb
    y_tip = hb * rng.uniform(0.5, 0.9)
    spine = np.where(u < 0.6, hb, hb + (y_tip - hb) * ((u - 0.6) / 0.4) ** 2)
    edge = y_tip * u ** rng.uniform(3, 6)
    w = np.linspace(0, 1, n_w)
    thick = t_spine * (1 - 0.75 * w)                                  # wedge: edge 1/4 of the spine
    ys = spine[:, None] + (edge - spine)[:, None] * w[None]
    top = np.stack([np.repeat(x[:, None], n_w, 1), ys, np.broadcast_to(thick / 2, ys.shape)], -1)
    bottom = top[:, ::-1].copy()
    bottom[..., 2] *= -1
    rings = np.concatenate([top, bottom], axis=1)
    tex = {}
    mats = [_textured("steel", "metal", rng, tex, 0),
            _textured("grip", "wood" if rng.random() < 0.6 else "plastic", rng, tex, 1)]
    Lh = L - Lb
    hw, ht = hb * rng.uniform(0.7, 1.0), L * rng.uniform(0.04, 0.06)
    xs = np.linspace(-Lh, 0.01 * L, int(rng.integers(10, 20)))
    bulge = 1 + 0.15 * np.sin(np.pi * (xs - xs[0]) / (xs[-1] - xs[0]))
    ang = 2 * np.pi * np.arange(20) / 20
    c, s_ = np.cos(ang), np.sin(ang)
    ex = 2.0 / rng.uniform(3, 5)                                      # superellipse cross-section
    cy, cz = np.sign(c) * np.abs(c) ** ex, np.sign(s_) * np.abs(s_) ** ex
    handle = np.stack([np.repeat(xs[:, None], 20, 1), hb * 0.5 + (hw / 2) * bulge[:, None] * cy[None],
                       (ht / 2) * bulge[:, None] * cz[None]], -1)
    parts = [loft(rings, "steel"), loft(handle, "grip")]
    for k in range(int(rng.integers(0, 4))):                         # rivets through the handle
        xr = -Lh * (0.2 + 0.6 * k / 3)
        rivet = revolve([0.003, 0.003], [-ht * 0.6, ht * 0.6], 12, "steel")
        parts.append(transformed(rivet, rotation_x(np.pi / 2), (xr, hb * 0.5, 0)))
    internal = rounded_box((Lh * 0.4, hw * 0.3, ht * 0.3), 0.0, "grip", n_flat=2, centre=(-Lh * 0.5, hb * 0.5, 0))
    return Model(parts, mats, tex), internal


def _cellphone(rng):
    W, Hh, T = rng.uniform(0.06, 0.08), rng.uniform(0.12, 0.16), rng.uniform(0.007, 0.011)
    tex = {}
    mats = [Material("body", _colour(rng, 0.05, 0.6), specular=0.5),
            _textured("screen", "screen", rng, tex, 0), Material("button", _colour(rng, 0.1, 0.5))]
    body = rounded_box((W, Hh, T), T * rng.uniform(0.3, 0.49), "body", n_flat=8, n_arc=4)
    m = W * rng.uniform(0.04, 0.08)
    screen = sheet((-W / 2 + m, -Hh / 2 + 2 * m, T / 2 + 0.0002), (W - 2 * m, 0, 0), (0, Hh - 4 * m, 0), "screen")
    parts = [body, screen]
    for k in range(int(rng.integers(1, 4))):                          # side buttons
        parts.append(rounded_box((0.003, Hh * 0.08, T * 0.4), 0.0008, "button",
                                 centre=(W / 2, Hh * (0.3 - 0.12 * k), 0)))
    lens = revolve([W * 0.06, W * 0.06], [0, 0.0015 + 0.5 * T], 24, "button")
    parts.append(transformed(lens, rotation_x(-np.pi / 2), (-W * 0.3, Hh * 0.4, 0)))
    if rng.random() < 0.3:                                            # a feature phone's keypad
        for i in range(3):
            for j in range(4):
                parts.append(rounded_box((W * 0.18, Hh * 0.05, 0.003), 0.001, "button",
                                         centre=(W * (i - 1) * 0.25, -Hh * (0.15 + 0.08 * j), T / 2)))
    internal = rounded_box((W * 0.4, Hh * 0.4, T * 0.3), 0.0, "body", n_flat=2)
    return Model(parts, mats, tex), internal


def _camera(rng):
    W, H, D = rng.uniform(0.09, 0.13), rng.uniform(0.06, 0.08), rng.uniform(0.03, 0.05)
    tex = {}
    mats = [_textured("leather", "plastic", rng, tex, 0), Material("metal", (0.6, 0.6, 0.62), specular=0.8),
            Material("glass", (0.05, 0.05, 0.08), specular=0.9, shininess=120)]
    parts = [rounded_box((W, H, D), D * rng.uniform(0.1, 0.3), "leather")]
    rl, ll = H * rng.uniform(0.25, 0.35), D * rng.uniform(0.3, 0.9)
    lens = revolve([rl * 1.05, rl, rl * 0.95, rl * 0.8], [0, ll * 0.3, ll, ll * 1.01], 40, "metal")
    parts.append(transformed(lens, rotation_x(np.pi / 2), (W * rng.uniform(-0.1, 0.15), 0, D / 2 - 0.002)))
    glass = revolve([rl * 0.78, rl * 0.78], [0, 0.002], 40, "glass")
    parts.append(transformed(glass, rotation_x(np.pi / 2), (parts[-1].vertices[:, 0].mean(), 0, D / 2 + ll - 0.001)))
    parts.append(revolve([W * 0.06, W * 0.06], [H / 2 - 0.002, H / 2 + 0.006], 24, "metal"))   # shutter
    parts[-1] = transformed(parts[-1], translation=(W * 0.3, 0, 0))
    if rng.random() < 0.6:                                            # viewfinder bump
        parts.append(rounded_box((W * 0.3, H * 0.25, D * 0.6), 0.003, "leather", centre=(0, H / 2, 0)))
    parts.append(rounded_box((W * 0.15, H * 0.8, D * 0.35), 0.004, "leather",
                             centre=(-W * 0.4, 0, D / 2)))                                 # grip
    internal = rounded_box((W * 0.4, H * 0.4, D * 0.4), 0.0, "leather", n_flat=2)
    return Model(parts, mats, tex), internal


def _remote(rng):
    L, W, T = rng.uniform(0.14, 0.22), rng.uniform(0.04, 0.055), rng.uniform(0.015, 0.025)
    tex = {}
    mats = [Material("case", _colour(rng, 0.05, 0.5)), Material("button", _colour(rng, 0.2, 0.9)),
            _textured("panel", "plastic", rng, tex, 0)]
    parts = [rounded_box((W, L, T), T * rng.uniform(0.2, 0.45), "case", n_flat=8, n_arc=4)]
    rows, cols = int(rng.integers(4, 8)), int(rng.integers(3, 4))
    rb = W * rng.uniform(0.06, 0.09)
    for i in range(rows):
        for j in range(cols):
            b = revolve([rb, rb * 0.9], [0, 0.003], 12, "button")
            parts.append(transformed(b, rotation_x(np.pi / 2),
                                     (W * (j - (cols - 1) / 2) * 0.26, L * (0.3 - 0.6 * i / rows), T / 2 - 0.001)))
    pad = revolve([W * 0.2, W * 0.18], [0, 0.003], 32, "button")
    parts.append(transformed(pad, rotation_x(np.pi / 2), (0, L * 0.38, T / 2 - 0.001)))
    parts.append(sheet((-W * 0.35, -L * 0.45, T / 2 + 0.0003), (W * 0.7, 0, 0), (0, L * 0.12, 0), "panel"))
    internal = rounded_box((W * 0.4, L * 0.4, T * 0.3), 0.0, "case", n_flat=2)
    return Model(parts, mats, tex), internal


def _sphere(rng):
    R = rng.uniform(0.03, 0.06)
    ang = np.linspace(-np.pi / 2, np.pi / 2, 33)[1:-1]
    tex = {}
    mats = [_textured("surface", "plastic", rng, tex, 0)]
    internal = revolve([0.3 * R, 0.3 * R], [-0.3 * R, 0.3 * R], 12, "surface")
    return Model([revolve(R * np.cos(ang), R * np.sin(ang), 48, "surface")], mats, tex), internal


def _cube(rng):
    a = rng.uniform(0.04, 0.08)
    tex = {}
    mats = [_textured("surface", "plastic", rng, tex, 0)]
    internal = rounded_box((a * 0.3,) * 3, 0.0, "surface", n_flat=2)
    return Model([rounded_box((a, a, a), a * rng.uniform(0.0, 0.05), "surface", n_flat=8, n_arc=2)],
                 mats, tex), internal


BUILDERS = {"bottle": _bottle, "bowl": _bowl, "can": _can, "jar": _jar, "knife": _knife,
            "cellphone": _cellphone, "camera": _camera, "remote": _remote, "mug": _mug,
            "sphere": _sphere, "cube": _cube}


# ---------------------------------------------------------------- defects

def _punch_hole(part: TexturedPart, face: int, size: float) -> None:
    """Replace a triangle by a ring of 6 around a missing inner triangle of longest edge ~size."""
    a, b, c = part.faces[face]
    ta, tb, tc = part.face_uvs[face]
    tri = part.vertices[[a, b, c]]
    longest = np.linalg.norm(tri - np.roll(tri, 1, axis=0), axis=1).max()
    s = min(0.5, size / max(longest, 1e-12))
    centre, uv_centre = tri.mean(axis=0), part.uvs[[ta, tb, tc]].mean(axis=0)
    n, m = len(part.vertices), len(part.uvs)
    part.vertices = np.concatenate([part.vertices, centre + s * (tri - centre)])
    part.uvs = np.concatenate([part.uvs, uv_centre + s * (part.uvs[[ta, tb, tc]] - uv_centre)])
    ring, ring_uv = [], []
    for (p, q), (i, j) in zip(((a, b), (b, c), (c, a)), ((0, 1), (1, 2), (2, 0))):
        ring += [(p, q, n + j), (p, n + j, n + i)]
    for (p, q), (i, j) in zip(((ta, tb), (tb, tc), (tc, ta)), ((0, 1), (1, 2), (2, 0))):
        ring_uv += [(p, q, m + j), (p, m + j, m + i)]
    keep = np.arange(len(part.faces)) != face
    part.faces = np.concatenate([part.faces[keep], ring])
    part.face_uvs = np.concatenate([part.face_uvs[keep], ring_uv])


def add_defects(model: Model, internal: TexturedPart, rng: np.random.Generator,
                primitive: bool = False) -> Model:
    """The defects of real ShapeNet files, applied in place to a unit-normalised model (the
    internal part already normalised with it); primitives get the mild ones only."""
    parts = model.parts
    main = parts[0]
    # A crack: the faces on one side of a random plane get their own copies of their vertices.
    normal = rng.normal(size=3)
    centroids = main.vertices[main.faces].mean(axis=1)
    side = (centroids - main.vertices.mean(axis=0)) @ normal > 0
    moved = np.unique(main.faces[side])
    remap = np.arange(len(main.vertices))
    remap[moved] = len(main.vertices) + np.arange(len(moved))
    main.vertices = np.concatenate([main.vertices, main.vertices[moved]])
    main.faces = np.where(side[:, None], remap[main.faces], main.faces)
    if not primitive:
        # Small holes (longest edge ~1 mm at ObMan scale), and an internal part.
        for face in rng.choice(len(main.faces), size=int(rng.integers(1, 4)), replace=False):
            _punch_hole(main, int(face), rng.uniform(0.002, 0.005))
        parts.append(internal)
    for part in parts:
        # Inconsistent winding, then duplicate faces (some reversed).
        flip = rng.random(len(part.faces)) < 0.08
        part.faces[flip] = part.faces[flip][:, ::-1]
        part.face_uvs[flip] = part.face_uvs[flip][:, ::-1]
        dup = np.nonzero(rng.random(len(part.faces)) < 0.03)[0]
        rev = rng.random(len(dup)) < 0.5
        new_f, new_t = part.faces[dup].copy(), part.face_uvs[dup].copy()
        new_f[rev], new_t[rev] = new_f[rev][:, ::-1], new_t[rev][:, ::-1]
        part.faces = np.concatenate([part.faces, new_f])
        part.face_uvs = np.concatenate([part.face_uvs, new_t])
    return model


# ---------------------------------------------------------------- writing

def normalise(parts: list[TexturedPart], internal: TexturedPart) -> None:
    """Centre on the bounding box and scale its diagonal to 1, as ShapeNetCore.v2 does (in place);
    the internal part moves with the others."""
    allv = np.concatenate([p.vertices for p in parts])
    lo, hi = allv.min(axis=0), allv.max(axis=0)
    centre, diag = (lo + hi) / 2, np.linalg.norm(hi - lo)
    for p in parts + [internal]:
        p.vertices = (p.vertices - centre) / diag


def build_model(category: str, rng: np.random.Generator) -> Model:
    """One unit-normalised model of a category, defects included."""
    model, internal = BUILDERS[category](rng)
    normalise(model.parts, internal)
    return add_defects(model, internal, rng, primitive=category in PRIMITIVES)


def model_id(category: str, index: int, seed: int) -> str:
    """A ShapeNet-like 32-hex model id, stable for (seed, category, index)."""
    return stage_rng(seed, "objects.procedural.id", category, index).bytes(16).hex()


def write_model(model_dir: Path, model: Model) -> Path:
    """Write one model in the ShapeNetCore.v2 layout under model_dir; returns the OBJ path."""
    (model_dir / "models").mkdir(parents=True, exist_ok=True)
    (model_dir / "images").mkdir(exist_ok=True)
    for name, img in model.textures.items():
        Image.fromarray((np.clip(img, 0, 1) * 255).astype(np.uint8)).save(model_dir / "images" / name, quality=90)
    write_mtl(model_dir / "models" / "model_normalized.mtl", model.materials)
    obj = model_dir / "models" / "model_normalized.obj"
    write_obj(obj, model.parts, "model_normalized.mtl")
    allv = np.concatenate([p.vertices for p in model.parts])
    lo, hi = allv.min(axis=0), allv.max(axis=0)
    (model_dir / "models" / "model_normalized.json").write_text(json.dumps(
        {"min": lo.tolist(), "max": hi.tolist(), "centroid": allv.mean(axis=0).tolist(),
         "numVertices": int(len(allv)), "generator": f"obman-gen procedural v{GENERATOR_VERSION}"}))
    return obj


def write_procedural_shapenet(root: Path, categories, per_class: int, seed: int,
                              primitives=()) -> list[Path]:
    """Write per_class models of each category (and each primitive) under root; returns OBJ paths.

    Model k of a category depends only on (seed, category, k): any subset can be rebuilt alone.
    A model folder already holding its OBJ from the same generator version is kept as is.
    """
    root = Path(root)
    written = []
    for category in list(categories) + list(primitives):
        folder = root / class_folder(category)
        for k in range(per_class):
            model_dir = folder / model_id(category, k, seed)
            obj = model_dir / "models" / "model_normalized.obj"
            stamp = model_dir / "models" / "model_normalized.json"
            if not (obj.is_file() and stamp.is_file()
                    and f"v{GENERATOR_VERSION}" in stamp.read_text(errors="replace")):
                write_model(model_dir, build_model(category, stage_rng(seed, "objects.procedural", category, k)))
            written.append(obj)
    return written
