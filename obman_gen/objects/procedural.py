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
from scipy.interpolate import PchipInterpolator

from obman_gen.objects.objfile import Material, TexturedPart, write_mtl, write_obj
from obman_gen.objects.shapes import (
    loft,
    revolve,
    rotation_x,
    rotation_z,
    rounded_box,
    rounded_slab,
    section_points,
    sheet,
    transformed,
    tube,
)
from obman_gen.objects.synsets import PRIMITIVES, class_folder
from obman_gen.seeds import stage_rng
from obman_gen.verified import CorruptProduct, read_verified, seal, warn_rebuilding, write_verified

GENERATOR_VERSION = 3  # 3: kinds within each category (ShapeNet-like sub-types and parts)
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
# Within a category a builder first draws a kind (the sub-types ShapeNet's class holds: wine, beer and
# water bottles, jugs; mugs with C, D or ear handles, travel mugs; chef knives, cleavers, daggers ...),
# then the kind's proportions, and then its optional parts (lids, caps, handles, buttons, bevels), so
# the part count and silhouette vary within a class as they do in ShapeNetCore.v2.

def _profile(points, n):
    """Smooth profile through control points (radius, height) resampled to n stations (monotone
    cubic through the points, parametrised by their index)."""
    pts = np.asarray(points, float)
    t = np.linspace(0, 1, len(pts))
    ts = np.linspace(0, 1, n)
    return PchipInterpolator(t, pts[:, 0])(ts), PchipInterpolator(t, pts[:, 1])(ts)


def _textured(name, kind, rng, textures, index):
    file = f"texture{index}.jpg"
    textures[file] = {"label": _label_texture, "wood": _wood_texture, "metal": _metal_texture,
                      "screen": _screen_texture, "plastic": _plastic_texture}[kind](rng)
    return Material(name, (0.8, 0.8, 0.8), f"../images/{file}")


def _kind(rng, weights: dict[str, float]) -> str:
    names = list(weights)
    p = np.array([weights[k] for k in names], float)
    return names[int(rng.choice(len(names), p=p / p.sum()))]


def _section(rng, p_round=0.7, oval=(0.5, 0.85), square=(3.0, 6.0)):
    """Cross-section of a lathed body, (aspect, power): mostly round, else oval or rounded square."""
    u = rng.random()
    if u < p_round:
        return 1.0, 2.0
    if u < p_round + (1 - p_round) / 2:
        return rng.uniform(*oval), 2.0
    return rng.uniform(0.75, 1.0), rng.uniform(*square)


def _radius_at(r, y, height):
    """Radius of a profile (r, y) at a height (y increasing along the outer wall)."""
    return float(np.interp(height, y, r))


def _loop_path(x0, y_lo, y_hi, reach, n, power=2.0, z=0.0, x1=None):
    """Planar handle path leaving a wall at (x0, y_hi), reaching out by `reach` and back to (x1, y_lo):
    a half ellipse (power 2, a C) or a squarer loop (power > 2, a D)."""
    s = np.linspace(0, 1, n)
    a = np.pi * s
    out = np.abs(np.sin(a)) ** (2 / power)
    up = np.sign(np.cos(a)) * np.abs(np.cos(a)) ** (2 / power)
    x1 = x0 if x1 is None else x1
    base = x0 + (x1 - x0) * s
    return np.stack([base + reach * out, (y_lo + y_hi) / 2 + (y_hi - y_lo) / 2 * up, np.full(n, z)], 1)


def _cap(rng, r_neck, y_top, seg, material, kind):
    """A bottle or jar closure around a neck of radius r_neck ending at y_top, overlapping it."""
    if kind == "screw":
        h = r_neck * rng.uniform(0.9, 1.8)
        rr = r_neck * rng.uniform(1.1, 1.25)
        return [revolve([rr * 0.98, rr, rr, rr * 0.95], [y_top - 0.75 * h, y_top - 0.7 * h, y_top + 0.22 * h,
                                                        y_top + 0.25 * h], seg, material)]
    if kind == "crown":
        h = r_neck * rng.uniform(0.4, 0.7)
        return [revolve([r_neck * 1.12, r_neck * 1.15, r_neck * 1.05], [y_top - 0.6 * h, y_top + 0.3 * h,
                                                                       y_top + 0.4 * h], seg, material)]
    if kind == "cork":
        h = r_neck * rng.uniform(0.8, 1.6)
        return [revolve([r_neck * 0.8, r_neck * 0.85], [y_top - 0.8 * h, y_top + 0.5 * h], seg, material)]
    if kind == "capsule":                                   # wine foil over the neck top
        h = r_neck * rng.uniform(2.5, 5.0)
        return [revolve([r_neck * 1.04, r_neck * 1.06, r_neck * 1.02], [y_top - h, y_top + 0.05 * h,
                                                                       y_top + 0.08 * h], seg, material)]
    if kind == "flip":
        h = r_neck * rng.uniform(1.2, 2.0)
        rr = r_neck * rng.uniform(1.3, 1.8)
        return [revolve([rr, rr, rr * 0.85], [y_top - 0.6 * h, y_top + 0.3 * h, y_top + 0.45 * h], seg, material)]
    # pump: collar, stem and a head with a nozzle
    collar = r_neck * rng.uniform(1.15, 1.3)
    h = r_neck * 1.2
    stem_h = r_neck * rng.uniform(1.0, 3.0)
    head = r_neck * rng.uniform(1.0, 1.6)
    parts = [revolve([collar, collar], [y_top - 0.7 * h, y_top + 0.3 * h], seg, material),
             revolve([0.35 * r_neck, 0.35 * r_neck], [y_top, y_top + 0.3 * h + stem_h + 0.2 * head], 16, material),
             rounded_box((head * 1.4, head * 0.6, head), head * 0.2, material,
                         centre=(0, y_top + 0.3 * h + stem_h + 0.3 * head, 0))]
    nozzle = revolve([0.18 * head, 0.15 * head], [0, head * rng.uniform(0.9, 1.6)], 12, material)
    parts.append(transformed(nozzle, rotation_z(-np.pi / 2), (head * 0.5, y_top + 0.3 * h + stem_h + 0.35 * head, 0)))
    return parts


def _bottle(rng):
    kind = _kind(rng, {"wine": 0.22, "beer": 0.16, "water": 0.2, "jug": 0.1, "flask": 0.16, "spray": 0.08,
                       "pump": 0.08})
    aspect, power = 1.0, 2.0
    cap = "screw"
    ridges = 0
    if kind == "wine":
        H, R = rng.uniform(0.26, 0.34), rng.uniform(0.032, 0.045)
        sh, sl = rng.uniform(0.5, 0.66), rng.uniform(0.08, 0.16)
        rn, round_ = rng.uniform(0.28, 0.36), rng.uniform(0.7, 0.9)
        cap = _kind(rng, {"capsule": 0.6, "cork": 0.25, "screw": 0.15})
    elif kind == "beer":
        H, R = rng.uniform(0.2, 0.26), rng.uniform(0.028, 0.036)
        sh, sl = rng.uniform(0.4, 0.58), rng.uniform(0.14, 0.25)
        rn, round_ = rng.uniform(0.32, 0.42), rng.uniform(0.45, 0.7)
        cap = "crown"
    elif kind == "water":
        H, R = rng.uniform(0.17, 0.3), rng.uniform(0.03, 0.045)
        sh, sl = rng.uniform(0.62, 0.8), rng.uniform(0.06, 0.14)
        rn, round_ = rng.uniform(0.38, 0.6), rng.uniform(0.6, 0.9)
        ridges = int(rng.integers(0, 8))
        aspect, power = _section(rng, 0.8)
    elif kind == "jug":
        H, R = rng.uniform(0.2, 0.3), rng.uniform(0.055, 0.08)
        sh, sl = rng.uniform(0.55, 0.72), rng.uniform(0.12, 0.2)
        rn, round_ = rng.uniform(0.22, 0.32), rng.uniform(0.55, 0.85)
        aspect, power = _section(rng, 0.5, square=(3.0, 5.0))
    elif kind == "flask":
        H, R = rng.uniform(0.14, 0.24), rng.uniform(0.03, 0.05)
        sh, sl = rng.uniform(0.72, 0.86), rng.uniform(0.05, 0.1)
        rn, round_ = rng.uniform(0.3, 0.5), rng.uniform(0.6, 0.9)
        aspect, power = rng.uniform(0.4, 0.75), (2.0 if rng.random() < 0.6 else rng.uniform(3, 5))
        cap = _kind(rng, {"flip": 0.6, "screw": 0.4})
    else:                                                   # spray or pump dispensers
        H, R = rng.uniform(0.14, 0.22), rng.uniform(0.03, 0.045)
        sh, sl = rng.uniform(0.7, 0.85), rng.uniform(0.05, 0.1)
        rn, round_ = rng.uniform(0.35, 0.5), rng.uniform(0.6, 0.9)
        aspect, power = _section(rng, 0.6)
        cap = "pump"
    rn *= R
    waist = rng.uniform(0.85, 1.0) if rng.random() < 0.4 else 1.0
    neck_top = H * rng.uniform(0.92, 0.97)
    seg = int(rng.integers(32, 72))
    y_sh = sh * H
    y_neck = min((sh + sl) * H, neck_top - 0.01)
    ctrl = [(0.85 * R, 0), (R, 0.02 * H), (R * waist, 0.5 * y_sh), (R, y_sh),
            (rn + (R - rn) * round_, 0.5 * (y_sh + y_neck)), (rn, y_neck), (rn, neck_top)]
    if cap in ("crown", "capsule", "cork") or rng.random() < 0.5:
        ctrl.append((rn * 1.1, neck_top + 0.004))            # a lip
    r, y = _profile(ctrl, int(rng.integers(24, 44)))
    if ridges:                                               # grip ridges around the body
        zone = (y > 0.1 * H) & (y < 0.9 * y_sh)
        r = np.where(zone, r * (1 - 0.06 * (0.5 + 0.5 * np.cos(2 * np.pi * ridges * y / y_sh))), r)
    tex = {}
    mats = [Material("glass", _colour(rng, 0.2, 0.9), specular=0.8, shininess=90),
            Material("cap", _colour(rng)), _textured("label", "label", rng, tex, 0)]
    parts = [revolve(r, y, seg, "glass", aspect=aspect, power=power)]
    parts += _cap(rng, rn, neck_top, seg, "cap", cap)
    if rng.random() < 0.75:                                  # a label following the body
        y0, y1 = sorted(rng.uniform(0.1, 0.9, 2) * y_sh)
        y1 = max(y1, y0 + 0.15 * y_sh)
        ly = np.linspace(y0, y1, 8)
        parts.append(revolve(np.interp(ly, y, r) * 1.004, ly, seg, "label", caps=False, aspect=aspect, power=power))
    if kind == "jug" and rng.random() < 0.8:                # a handle from the shoulder to the body
        y_hi, y_lo = 0.5 * (y_sh + y_neck), y_sh * rng.uniform(0.35, 0.6)
        x_hi, x_lo = _radius_at(r, y, y_hi) * 0.9, _radius_at(r, y, y_lo) * 0.95
        path = _loop_path(x_hi, y_lo, y_hi, R * rng.uniform(0.35, 0.6), 24, rng.uniform(2, 4), x1=x_lo)
        parts.append(tube(path, R * rng.uniform(0.08, 0.14), R * rng.uniform(0.1, 0.16), "glass"))
    internal = revolve([0.4 * R * aspect, 0.4 * R * aspect], [0.2 * H, 0.4 * H], 16, "glass")
    return Model(parts, mats, tex), internal


def _can(rng):
    kind = _kind(rng, {"soda": 0.35, "slim": 0.12, "food": 0.25, "tuna": 0.1, "tin": 0.1, "oval": 0.08})
    seg = int(rng.integers(40, 80))
    aspect, power = 1.0, 2.0
    ribs, tab, bail = 0, False, False
    if kind == "soda":
        R = rng.uniform(0.030, 0.034)
        H, tab = R * 2 * rng.uniform(1.6, 2.1), rng.random() < 0.85
    elif kind == "slim":
        R = rng.uniform(0.026, 0.03)
        H, tab = R * 2 * rng.uniform(2.4, 3.2), rng.random() < 0.85
    elif kind == "food":
        R = rng.uniform(0.034, 0.055)
        H, ribs = R * 2 * rng.uniform(0.9, 1.5), int(rng.integers(0, 12))
    elif kind == "tuna":
        R = rng.uniform(0.04, 0.055)
        H, ribs = R * 2 * rng.uniform(0.3, 0.55), int(rng.integers(0, 4))
    elif kind == "tin":
        R = rng.uniform(0.04, 0.07)
        H, bail = R * 2 * rng.uniform(0.8, 1.3), rng.random() < 0.6
    else:
        R = rng.uniform(0.035, 0.055)
        H = R * 2 * rng.uniform(0.3, 0.7)
        aspect, power = rng.uniform(0.45, 0.7), (2.0 if rng.random() < 0.6 else rng.uniform(3, 6))
    if kind in ("soda", "slim"):                             # necked top and domed bottom
        neck = rng.uniform(0.8, 0.9)
        ctrl = [(0.75 * R, 0), (R, 0.06 * H), (R, 0.88 * H), (neck * R, 0.97 * H), (neck * R * 1.03, H)]
    else:                                                    # rolled beads at both ends
        bead = rng.uniform(1.01, 1.04)
        ctrl = [(R * 0.98, 0), (R * bead, 0.015 * H), (R, 0.04 * H), (R, 0.96 * H), (R * bead, 0.985 * H),
                (R * 0.98, H)]
    r, y = _profile(ctrl, int(rng.integers(16, 32)))
    if ribs:
        r = r.copy()
        zone = (y > 0.1 * H) & (y < 0.9 * H)
        r[zone] *= 1 - 0.025 * (0.5 + 0.5 * np.cos(2 * np.pi * ribs * (y[zone] - 0.1 * H) / (0.8 * H)))
    tex = {}
    mats = [_textured("print", "label", rng, tex, 0), Material("lid", (0.75, 0.75, 0.78), specular=0.7),
            Material("tab", (0.7, 0.7, 0.72), specular=0.7)]
    parts = [revolve(r, y, seg, "print", aspect=aspect, power=power)]
    top = r[-1] * 0.97
    parts.append(revolve([top * 0.9, top * 0.9], [0.95 * H, H * 0.995], seg, "lid", aspect=aspect, power=power))
    if tab:
        parts.append(rounded_box((0.35 * R, 0.003, 0.2 * R), 0.001, "tab", centre=(0.3 * R, 0.995 * H, 0)))
    if kind == "tin" and rng.random() < 0.7:                 # a press lid standing proud
        parts.append(revolve([R * 0.9, R * 0.92, R * 0.6], [0.97 * H, 1.02 * H, 1.03 * H], seg, "lid"))
    if bail:                                                 # a wire handle over the top
        ang = np.linspace(0.05, np.pi - 0.05, 24)
        path = np.stack([R * 1.0 * np.cos(ang), 0.85 * H + R * 0.7 * np.sin(ang), np.zeros_like(ang)], 1)
        path[[0, -1], 0] *= 0.95
        parts.append(tube(path, 0.0015, 0.0015, "tab", n_around=8))
        for sx in (-1, 1):
            parts.append(rounded_box((0.006, 0.012, 0.012), 0.002, "tab", centre=(sx * R * 0.97, 0.85 * H, 0)))
    internal = revolve([0.5 * R * aspect, 0.5 * R * aspect], [0.3 * H, 0.6 * H], 16, "print")
    return Model(parts, mats, tex), internal


def _vessel_profile(rng, R, H, foot, wall, base, n, flare=0.0, power=None):
    """Closed profile of a double-walled vessel: outer wall up, rounded rim, inner wall down.
    `flare` turns the last tenth of the wall outward by that share of R (a lip)."""
    t = np.linspace(0, 1, n)
    p = rng.uniform(0.5, 1.5) if power is None else power
    if base >= H:  # a bowl too shallow for its floor: the cavity keeps a tenth of the height
        base = 0.9 * H
    outer_r = foot + (R - foot) * t ** p
    if flare:
        outer_r = outer_r + flare * R * np.clip((t - 0.85) / 0.15, 0, 1) ** 2
    outer_y = H * t
    inner_r = np.maximum(outer_r - wall, 0.002)[::-1]
    inner_y = np.maximum(outer_y, base)[::-1]
    keep = inner_y > base
    inner_r, inner_y = np.append(inner_r[keep], inner_r[keep][-1] * 0.98), np.append(inner_y[keep], base)
    rim = np.array([outer_r[-1] - 0.5 * wall])
    return (np.concatenate([outer_r, rim, inner_r]),
            np.concatenate([outer_y, [H + 0.4 * wall], inner_y]))


def _bowl(rng):
    kind = _kind(rng, {"round": 0.4, "deep": 0.2, "shallow": 0.15, "square": 0.1, "footed": 0.1, "eared": 0.05})
    D, seg = rng.uniform(0.12, 0.24), int(rng.integers(48, 96))
    R = D / 2
    aspect, power = 1.0, 2.0
    depth = {"round": (0.35, 0.6), "deep": (0.6, 0.9), "shallow": (0.15, 0.32), "square": (0.3, 0.55),
             "footed": (0.35, 0.6), "eared": (0.3, 0.5)}[kind]
    H = R * rng.uniform(*depth)
    wall = rng.uniform(0.004, 0.008)
    foot = R * (rng.uniform(0.3, 0.5) if kind != "deep" else rng.uniform(0.4, 0.65))
    flare = rng.uniform(0.03, 0.12) if kind == "shallow" or rng.random() < 0.2 else 0.0
    if kind == "square":
        aspect, power = rng.uniform(0.85, 1.0), rng.uniform(3.0, 6.0)
    pw = rng.uniform(0.35, 0.7) if kind in ("deep", "shallow") else None
    r, y = _vessel_profile(rng, R, H, foot, wall, max(rng.uniform(0.008, 0.014), H * 0.12),
                           int(rng.integers(14, 26)), flare, pw)
    tex = {}
    mats = [_textured("glaze", "plastic", rng, tex, 0)]
    foot_r = r[0]
    parts = [revolve(r, y, seg, "glaze", aspect=aspect, power=power)]
    if kind == "footed":                                     # a pedestal below the bowl
        fh = H * rng.uniform(0.25, 0.5)
        fr = foot_r * rng.uniform(0.9, 1.2)
        pr, py = _profile([(fr, -fh), (fr * 0.95, -0.9 * fh), (foot_r * 0.45, -0.5 * fh), (foot_r * 0.5, 0.004)], 12)
        parts.append(revolve(pr, py, seg, "glaze"))
    elif rng.random() < 0.7:                                 # a foot ring
        fh = rng.uniform(0.003, 0.008)
        parts.append(revolve([foot_r * 0.95, foot_r * 0.98], [-fh, 0.002], seg, "glaze", aspect=aspect, power=power))
    if kind == "eared" or rng.random() < 0.05:               # two small handles at the rim
        for sx in (-1, 1):
            y_hi = 0.92 * H
            y_lo = y_hi - R * rng.uniform(0.12, 0.2)
            x = _radius_at(r[: len(r) // 2], y[: len(y) // 2], (y_lo + y_hi) / 2)
            path = _loop_path(x - wall, y_lo, y_hi, R * rng.uniform(0.12, 0.2), 16, rng.uniform(2, 4))
            if sx < 0:
                path[:, 0] *= -1
            parts.append(tube(path, 0.004, 0.006, "glaze"))
    internal = sheet((-0.3 * foot_r, 0.004, -0.3 * foot_r), (0.6 * foot_r, 0, 0), (0, 0, 0.6 * foot_r), "glaze", 2)
    return Model(parts, mats, tex), internal


def _jar(rng):
    kind = _kind(rng, {"mason": 0.2, "round": 0.18, "square": 0.1, "cookie": 0.12, "vase": 0.28, "amphora": 0.05,
                       "apothecary": 0.07})
    seg = int(rng.integers(40, 72))
    aspect, power = 1.0, 2.0
    tex = {}
    mats = [Material("glass", _colour(rng, 0.3, 0.9), specular=0.8), Material("lid", _colour(rng)),
            _textured("label", "label", rng, tex, 0)]
    parts = []
    if kind in ("vase", "amphora"):                          # open top, narrow neck, flared rim
        H, R = rng.uniform(0.12, 0.35), rng.uniform(0.04, 0.09)
        belly = rng.uniform(0.25, 0.6)
        neck = rng.uniform(0.25, 0.7)
        rim = neck * rng.uniform(1.0, 1.8)
        ctrl = [(R * rng.uniform(0.4, 0.8), 0), (R, belly * H), (R * (neck + 1) / 2 * rng.uniform(0.8, 1.1),
                (belly + 1) / 2 * H * 0.95), (R * neck, 0.85 * H), (R * rim, H)]
        r_out, y_out = _profile(ctrl, int(rng.integers(20, 36)))
        wall = rng.uniform(0.004, 0.007)
        depth = H * rng.uniform(0.08, 0.25)                  # the mouth is hollow this deep
        inner_r = np.maximum(r_out - wall, 0.002)[::-1]
        keep = y_out[::-1] > H - depth
        r = np.concatenate([r_out, [r_out[-1] - 0.5 * wall], inner_r[keep], [inner_r[keep][-1] * 0.5]])
        y = np.concatenate([y_out, [H + 0.4 * wall], y_out[::-1][keep], [H - depth]])
        aspect, power = _section(rng, 0.85)
        parts.append(revolve(r, y, seg, "glass", aspect=aspect, power=power))
        if kind == "amphora" or rng.random() < 0.08:         # two handles from neck to shoulder
            y_hi, y_lo = 0.82 * H, (belly + 1) / 2 * H * 0.9
            for sx in (-1, 1):
                path = _loop_path(_radius_at(r_out, y_out, y_hi) * 0.85, y_lo, y_hi, R * rng.uniform(0.3, 0.5),
                                  20, rng.uniform(2, 3), x1=_radius_at(r_out, y_out, y_lo) * 0.9)
                if sx < 0:
                    path[:, 0] *= -1
                parts.append(tube(path, 0.004, 0.006, "glass"))
        r_body, H_body = R, H
    else:
        if kind == "mason":
            H, R = rng.uniform(0.1, 0.18), rng.uniform(0.035, 0.05)
        elif kind == "round":
            H, R = rng.uniform(0.08, 0.15), rng.uniform(0.04, 0.065)
        elif kind == "square":
            H, R = rng.uniform(0.08, 0.16), rng.uniform(0.035, 0.055)
            aspect, power = rng.uniform(0.8, 1.0), rng.uniform(3.5, 7.0)
        elif kind == "cookie":
            H, R = rng.uniform(0.12, 0.22), rng.uniform(0.055, 0.085)
        else:
            H, R = rng.uniform(0.15, 0.3), rng.uniform(0.04, 0.07)
        bulge = rng.uniform(1.05, 1.25) if kind in ("round", "cookie") else rng.uniform(0.97, 1.05)
        rneck = R * rng.uniform(0.6, 0.92)
        shoulder = rng.uniform(0.72, 0.86)
        ctrl = [(0.9 * R, 0), (R, 0.05 * H), (R * bulge, 0.45 * shoulder * H), (R, shoulder * H),
                ((R + rneck) / 2 * 1.02, (shoulder + 0.06) * H), (rneck, (shoulder + 0.11) * H), (rneck, 0.96 * H)]
        r, y = _profile(ctrl, int(rng.integers(16, 30)))
        parts.append(revolve(r, y, seg, "glass", aspect=aspect, power=power))
        lid = _kind(rng, {"screw": 0.5, "dome": 0.3, "stopper": 0.2 if kind in ("apothecary", "cookie") else 0.02})
        lid_h = rng.uniform(0.08, 0.18) * H
        y0 = 0.9 * H
        if lid == "screw":
            parts.append(revolve([rneck * 1.06, rneck * 1.08, rneck * 1.08, rneck * 1.02],
                                 [y0, y0 + 0.2 * lid_h, y0 + lid_h, y0 + 1.05 * lid_h], seg, "lid",
                                 aspect=aspect, power=power))
        elif lid == "dome":
            dr, dy = _profile([(rneck * 1.12, y0), (rneck * 1.12, y0 + 0.25 * lid_h), (rneck * 0.8, y0 + 0.8 * lid_h),
                               (rneck * 0.15, y0 + lid_h * rng.uniform(1.1, 1.6))], 10)
            parts.append(revolve(dr, dy, seg, "lid", aspect=aspect, power=power))
        else:                                                # a glass stopper with a ball or disc top
            parts.append(revolve([rneck * 0.9, rneck * 1.1, rneck * 0.4],
                                 [0.85 * H, y0 + 0.3 * lid_h, y0 + 0.5 * lid_h], seg, "glass"))
            k = rneck * rng.uniform(0.4, 0.9)
            ang = np.linspace(-np.pi / 2, np.pi / 2, 14)[1:-1]
            parts.append(revolve(k * np.cos(ang), y0 + 0.5 * lid_h + k * (1 + np.sin(ang)) * 0.9, 24, "glass"))
        if lid != "stopper" and rng.random() < 0.45:         # a knob on the lid
            kr = R * rng.uniform(0.12, 0.3)
            parts.append(revolve([kr, kr, kr * 0.7], [y0 + lid_h * 0.9, y0 + lid_h * 1.4, y0 + lid_h * 1.55], 24,
                                 "lid"))
        if rng.random() < 0.6:
            ly = np.linspace(0.2 * H, 0.6 * H, 8)
            parts.append(revolve(np.interp(ly, y, r) * 1.004, ly, seg, "label", caps=False, aspect=aspect, power=power))
        r_body, H_body = R, H
    internal = revolve([0.4 * r_body * aspect] * 2, [0.2 * H_body, 0.45 * H_body], 16, "glass")
    return Model(parts, mats, tex), internal


def _mug(rng):
    kind = _kind(rng, {"classic": 0.4, "tapered": 0.15, "barrel": 0.12, "espresso": 0.1, "tall": 0.12, "travel": 0.11})
    R, H = rng.uniform(0.035, 0.05), rng.uniform(0.08, 0.12)
    foot_k, pw = rng.uniform(0.85, 1.0), None
    if kind == "tapered":
        foot_k = rng.uniform(0.6, 0.8)
    elif kind == "espresso":
        R, H, foot_k = rng.uniform(0.028, 0.04), rng.uniform(0.05, 0.07), rng.uniform(0.6, 0.9)
    elif kind == "tall":
        R, H = rng.uniform(0.03, 0.042), rng.uniform(0.12, 0.16)
    elif kind == "travel":
        R, H, foot_k = rng.uniform(0.032, 0.042), rng.uniform(0.14, 0.19), rng.uniform(0.7, 0.9)
    wall, seg = rng.uniform(0.003, 0.006), int(rng.integers(48, 96))
    r, y = _vessel_profile(rng, R, H, R * foot_k, wall, rng.uniform(0.007, 0.012), int(rng.integers(10, 20)),
                           power=pw)
    n_out = int(np.argmax(y)) + 1
    ro, yo = r[:n_out], y[:n_out]
    if kind == "barrel":                                     # a belly in the middle of the wall
        b = rng.uniform(0.06, 0.14) * R * np.sin(np.pi * np.clip(y / H, 0, 1))
        r = r + b
        ro = r[:n_out]
    tex = {}
    mats = [_textured("ceramic", "label" if rng.random() < 0.5 else "plastic", rng, tex, 0),
            Material("handle", _colour(rng))]
    parts = [revolve(r, y, seg, "ceramic")]
    if kind == "travel":                                     # a lid with a sip spout
        lh = rng.uniform(0.012, 0.025)
        lr = ro[-1] * rng.uniform(1.0, 1.05)
        parts.append(revolve([lr, lr, lr * 0.92, lr * 0.85], [H - 0.01, H + 0.3 * lh, H + 0.9 * lh, H + lh], seg,
                             "handle"))
        parts.append(rounded_box((lr * 0.4, lh * 0.5, lr * 0.3), 0.002, "handle", centre=(lr * 0.55, H + lh, 0)))
    handle = _kind(rng, {"C": 0.4, "D": 0.3, "ear": 0.15, "loop": 0.15, "none": 0.0 if kind != "travel" else 0.6})
    if handle != "none":
        half_h = H * rng.uniform(*{"C": (0.25, 0.35), "D": (0.28, 0.4), "ear": (0.12, 0.2),
                                   "loop": (0.33, 0.42)}[handle])
        yc = H * rng.uniform(0.45, 0.55) if handle != "ear" else H * rng.uniform(0.55, 0.7)
        yc = min(yc, H - half_h - 0.006)
        yc = max(yc, half_h + 0.006)
        reach = {"C": (0.022, 0.04), "D": (0.022, 0.035), "ear": (0.012, 0.02), "loop": (0.03, 0.045)}[handle]
        x_hi = _radius_at(ro, yo, yc + half_h) - 0.5 * wall
        x_lo = _radius_at(ro, yo, yc - half_h) - 0.5 * wall
        path = _loop_path(x_hi, yc - half_h, yc + half_h, rng.uniform(*reach), int(rng.integers(16, 32)),
                          rng.uniform(3.0, 5.0) if handle == "D" else 2.0, x1=x_lo)
        a, b = rng.uniform(0.004, 0.007), rng.uniform(0.006, 0.01)
        if rng.random() < 0.25:                              # a flat strap
            a, b = rng.uniform(0.0025, 0.004), rng.uniform(0.008, 0.013)
        parts.append(tube(path, a, b, "handle"))
    internal = sheet((-0.3 * R, 0.003, -0.3 * R), (0.6 * R, 0, 0), (0, 0, 0.6 * R), "ceramic", 2)
    return Model(parts, mats, tex), internal


def _blade(rng, kind, Lb, hb, t_spine, n_x):
    """Blade rings along x in [0, Lb]: from the spine (or upper edge) to the cutting edge, top and
    bottom faces; a wedge thick at the spine, or (daggers) a diamond thick along the middle."""
    x = np.linspace(0, Lb, n_x)
    u = x / Lb
    if kind == "dagger":
        half = hb / 2 * (1 - u ** rng.uniform(1.2, 2.5)) + hb * 0.02
        top, bottom = hb / 2 + half, hb / 2 - half
    elif kind == "cleaver":
        top = np.full_like(u, hb) + hb * 0.05 * u
        bottom = hb * 0.02 * (1 - u) + hb * rng.uniform(-0.1, 0.05) * u
        corner = u > 0.92                                     # a rounded front corner
        top = np.where(corner, top - hb * 0.4 * ((u - 0.92) / 0.08) ** 2, top)
    elif kind in ("bread", "table"):
        tip = rng.uniform(0.75, 0.9)
        top = np.full_like(u, hb)
        bottom = np.zeros_like(u) + hb * np.clip((u - tip) / (1 - tip), 0, 1) ** 2 * 0.8
        top = np.where(u > tip, hb - hb * 0.2 * ((u - tip) / (1 - tip)) ** 2, top)
    else:                                                     # chef, paring, hunting: curved edge to a tip
        y_tip = hb * rng.uniform(0.5, 0.95)
        bend = rng.uniform(0.45, 0.75)
        top = np.where(u < bend, hb, hb + (y_tip - hb) * ((u - bend) / (1 - bend)) ** 2)
        bottom = y_tip * u ** rng.uniform(2.5, 6)
        if kind == "hunting":                                 # a clip point
            top = np.where(u > 0.7, top - hb * 0.25 * ((u - 0.7) / 0.3), top)
    bottom = np.minimum(bottom, top - hb * 0.04)
    n_w = 7
    w = np.linspace(0, 1, n_w)
    if kind == "dagger":
        thick = t_spine * (1 - 0.8 * np.abs(2 * w - 1))
    else:
        thick = t_spine * (1 - 0.75 * w)
    thick = np.broadcast_to(thick, (n_x, n_w)) * (1 - 0.5 * u[:, None] ** 2)
    ys = top[:, None] + (bottom - top)[:, None] * w[None]
    upper = np.stack([np.repeat(x[:, None], n_w, 1), ys, thick / 2], -1)
    lower = upper[:, ::-1].copy()
    lower[..., 2] *= -1
    return np.concatenate([upper, lower], axis=1)


def _knife(rng):
    kind = _kind(rng, {"chef": 0.3, "paring": 0.1, "bread": 0.12, "cleaver": 0.08, "hunting": 0.12, "dagger": 0.16,
                       "table": 0.12})
    L = rng.uniform(0.2, 0.34) if kind not in ("paring", "table") else rng.uniform(0.16, 0.24)
    blade_k = {"chef": (0.55, 0.66), "paring": (0.4, 0.5), "bread": (0.58, 0.68), "cleaver": (0.55, 0.65),
               "hunting": (0.5, 0.6), "dagger": (0.55, 0.72), "table": (0.45, 0.55)}[kind]
    height_k = {"chef": (0.08, 0.15), "paring": (0.1, 0.14), "bread": (0.07, 0.1), "cleaver": (0.2, 0.3),
                "hunting": (0.1, 0.14), "dagger": (0.08, 0.13), "table": (0.06, 0.09)}[kind]
    Lb, hb = L * rng.uniform(*blade_k), L * rng.uniform(*height_k)
    t_spine = L * rng.uniform(0.008, 0.014)
    rings = _blade(rng, kind, Lb, hb, t_spine, int(rng.integers(20, 40)))
    tex = {}
    mats = [_textured("steel", "metal", rng, tex, 0),
            _textured("grip", "wood" if rng.random() < 0.5 else "plastic", rng, tex, 1)]
    grip_mat = "steel" if kind == "table" and rng.random() < 0.6 else "grip"
    Lh = L - Lb
    y_h = hb * 0.5 if kind in ("dagger", "cleaver") else hb * rng.uniform(0.35, 0.6)
    hw = min(hb, L * 0.09) * rng.uniform(0.65, 1.0) if kind != "table" else hb * rng.uniform(0.6, 0.9)
    ht = L * rng.uniform(0.035, 0.065)
    n_h = int(rng.integers(12, 24))
    xs = np.linspace(-Lh, 0.015 * L, n_h)
    s = (xs - xs[0]) / (xs[-1] - xs[0])
    bulge = 1 + rng.uniform(0.0, 0.25) * np.sin(np.pi * s) - rng.uniform(0.0, 0.2) * s
    if rng.random() < 0.25:                                   # finger grooves
        bulge = bulge * (1 - 0.06 * (0.5 + 0.5 * np.cos(2 * np.pi * 4 * s)) * (s > 0.35))
    bulge[0] *= rng.uniform(0.9, 1.2)                         # butt end
    ang = 2 * np.pi * np.arange(20) / 20
    c, s_ = np.cos(ang), np.sin(ang)
    ex = 2.0 / rng.uniform(2, 5)                              # superellipse cross-section
    cy, cz = np.sign(c) * np.abs(c) ** ex, np.sign(s_) * np.abs(s_) ** ex
    drop = rng.uniform(-0.15, 0.15) * hw * s ** 2             # a curved handle
    handle = np.stack([np.repeat(xs[:, None], 20, 1), y_h + drop[:, None] + (hw / 2) * bulge[:, None] * cy[None],
                       (ht / 2) * bulge[:, None] * cz[None]], -1)
    parts = [loft(rings, "steel"), loft(handle, grip_mat)]
    if kind in ("dagger", "hunting") or rng.random() < 0.2:   # a guard (crossguard on daggers)
        gh = hb * (rng.uniform(1.4, 2.2) if kind == "dagger" else rng.uniform(1.05, 1.3))
        parts.append(rounded_box((L * rng.uniform(0.015, 0.03), gh, ht * rng.uniform(1.0, 1.4)), 0.002, "steel",
                                 centre=(0.005 * L, y_h if kind == "dagger" else hb * 0.5, 0)))
    elif rng.random() < 0.5:                                  # a bolster
        parts.append(revolve([ht * 0.55, ht * 0.6, ht * 0.5], [-0.01 * L, 0.0, 0.03 * L], 16, "steel",
                             aspect=hw / ht * 0.95))
        parts[-1] = transformed(parts[-1], rotation_z(-np.pi / 2), (0.0, y_h, 0))
    if kind == "dagger" or rng.random() < 0.15:               # a pommel
        pr = max(hw, ht) * rng.uniform(0.55, 0.75)
        ang2 = np.linspace(-np.pi / 2, np.pi / 2, 12)[1:-1]
        pom = revolve(pr * np.cos(ang2), pr * np.sin(ang2), 20, "steel")
        parts.append(transformed(pom, translation=(-Lh - 0.3 * pr, y_h + drop[0], 0)))
    if kind not in ("table", "dagger"):
        for k in range(int(rng.integers(0, 4))):              # rivets through the handle
            xr = -Lh * (0.2 + 0.6 * k / 3)
            rivet = revolve([0.003, 0.003], [-ht * 0.6, ht * 0.6], 12, "steel")
            parts.append(transformed(rivet, rotation_x(np.pi / 2), (xr, y_h + drop[n_h // 2 - 1] * 0, 0)))
    internal = rounded_box((Lh * 0.4, hw * 0.3, ht * 0.3), 0.0, "grip", n_flat=2, centre=(-Lh * 0.5, y_h, 0))
    return Model(parts, mats, tex), internal


def _lenses(rng, parts, x, y, z, r, count, material):
    """A camera bump's lenses: discs standing out of a back face at height z, facing +z."""
    for k in range(count):
        lens = revolve([r, r * 0.9], [0, 0.0015], 20, material)
        parts.append(transformed(lens, rotation_x(-np.pi / 2), (x, y - k * 2.4 * r, z - 0.0005)))


def _cellphone(rng):
    kind = _kind(rng, {"smart": 0.45, "feature": 0.2, "flip": 0.14, "rugged": 0.1, "mini": 0.08})
    tex = {}
    mats = [Material("body", _colour(rng, 0.05, 0.6), specular=0.5),
            _textured("screen", "screen", rng, tex, 0), Material("button", _colour(rng, 0.1, 0.5))]
    W = rng.uniform(0.055, 0.085)
    Hh = W * rng.uniform(*{"smart": (1.7, 2.35), "feature": (1.9, 2.5), "flip": (1.6, 2.0), "rugged": (1.7, 2.0),
                           "mini": (1.6, 2.2)}[kind])
    if kind == "mini":
        W, Hh = W * 0.7, Hh * 0.7
    T = W * rng.uniform(*{"smart": (0.08, 0.17), "feature": (0.16, 0.24), "flip": (0.12, 0.18),
                          "rugged": (0.2, 0.3), "mini": (0.15, 0.22)}[kind])
    corner = T * rng.uniform(0.3, 0.49)
    parts = []
    if kind == "flip":                                        # two halves on a hinge, open
        open_ = rng.uniform(np.pi * 0.75, np.pi * 0.95)
        half = Hh / 2
        lower = rounded_box((W, half, T), corner, "body", n_flat=6, n_arc=3, centre=(0, -half / 2, 0))
        upper = rounded_box((W, half, T * 0.8), corner * 0.8, "body", n_flat=6, n_arc=3, centre=(0, half / 2, 0))
        rot = rotation_x(np.pi - open_)
        upper = transformed(upper, rot, (0, 0, 0))
        hinge = revolve([T * 0.55, T * 0.55], [-W * 0.45, W * 0.45], 20, "body")
        parts += [lower, upper, transformed(hinge, rotation_z(np.pi / 2))]
        m = W * 0.1
        scr = sheet((-W / 2 + m, m, T * 0.4 + 0.0002), (W - 2 * m, 0, 0), (0, half - 2 * m, 0), "screen")
        parts.append(transformed(scr, rot))
        for i in range(3):
            for j in range(4):
                parts.append(rounded_box((W * 0.2, half * 0.1, 0.003), 0.001, "button",
                                         centre=(W * (i - 1) * 0.27, -half * (0.25 + 0.17 * j), T / 2)))
    else:
        outline = rng.uniform(3.5, 12.0) if kind != "rugged" else rng.uniform(5.0, 14.0)
        parts.append(rounded_slab(W, Hh, T, outline, corner, "body", n_around=int(rng.integers(40, 72))))
        m = W * rng.uniform(0.03, 0.08)
        if kind in ("smart", "rugged"):
            screen = sheet((-W / 2 + m, -Hh / 2 + 1.5 * m, T / 2 + 0.0002), (W - 2 * m, 0, 0), (0, Hh - 3 * m, 0),
                           "screen")
        else:                                                 # small screen above a keypad
            screen = sheet((-W / 2 + 2 * m, Hh * 0.02, T / 2 + 0.0002), (W - 4 * m, 0, 0), (0, Hh * 0.4, 0), "screen")
            rows, cols = int(rng.integers(4, 6)), 3
            for i in range(cols):
                for j in range(rows):
                    parts.append(rounded_box((W * 0.2, Hh * 0.05, 0.003), 0.001, "button",
                                             centre=(W * (i - 1) * 0.27, -Hh * (0.06 + 0.38 * j / rows), T / 2)))
            if rng.random() < 0.3:                            # an antenna stub
                parts.append(revolve([W * 0.06, W * 0.05], [Hh / 2 - 0.004, Hh / 2 + Hh * rng.uniform(0.08, 0.2)],
                                     12, "body"))
                parts[-1] = transformed(parts[-1], translation=(W * 0.3, 0, 0))
        parts.append(screen)
        if kind == "rugged":                                  # bumpers on the corners
            for sx in (-1, 1):
                for sy in (-1, 1):
                    parts.append(rounded_box((W * 0.2, W * 0.2, T * 1.08), T * 0.3, "button",
                                             centre=(sx * W * 0.42, sy * (Hh / 2 - W * 0.08), 0)))
        for k in range(int(rng.integers(0, 4))):              # side buttons
            parts.append(rounded_box((0.003, Hh * rng.uniform(0.05, 0.12), T * 0.4), 0.0008, "button",
                                     centre=(W / 2, Hh * (0.3 - 0.12 * k), 0)))
        n_lens = int(rng.integers(1, 5)) if kind == "smart" else 1
        lr = W * rng.uniform(0.05, 0.09)
        lx, ly = -W * rng.uniform(0.15, 0.3), Hh * rng.uniform(0.33, 0.42)
        if n_lens > 1 and rng.random() < 0.7:                 # a camera bump under the lenses
            bh = 2.4 * lr * n_lens
            parts.append(rounded_box((lr * 3, bh, 0.0025), lr * rng.uniform(0.3, 0.9), "body",
                                     centre=(lx, ly - bh / 2 + 1.2 * lr, -T / 2 - 0.0008)))
        _lenses(rng, parts, lx, ly, -T / 2 - 0.0015, lr, n_lens, "button")
    internal = rounded_box((W * 0.4, Hh * 0.2, T * 0.3), 0.0, "body", n_flat=2, centre=(0, -Hh * 0.15, 0))
    return Model(parts, mats, tex), internal


def _lens_barrel(rng, rl, ll, n_rings, material):
    """A lens barrel of stacked rings along +y from 0 to ll, narrowing or widening step by step."""
    ys = np.linspace(0, ll, n_rings + 1)
    radii, heights = [], []
    for k in range(n_rings):
        rk = rl * (1 + rng.uniform(-0.12, 0.12))
        radii += [rk, rk]
        heights += [ys[k], ys[k + 1]]
    radii[-1] *= 0.92
    return revolve(radii, heights, 40, material)


def _camera(rng):
    kind = _kind(rng, {"compact": 0.3, "dslr": 0.28, "mirrorless": 0.14, "action": 0.1, "instant": 0.1,
                       "rangefinder": 0.08})
    tex = {}
    mats = [_textured("leather", "plastic", rng, tex, 0), Material("metal", (0.6, 0.6, 0.62), specular=0.8),
            Material("glass", (0.05, 0.05, 0.08), specular=0.9, shininess=120)]
    if kind == "action":
        W = rng.uniform(0.04, 0.06)
        H, D = W * rng.uniform(0.65, 0.9), W * rng.uniform(0.4, 0.7)
    elif kind == "instant":
        W = rng.uniform(0.11, 0.15)
        H, D = W * rng.uniform(0.75, 1.0), W * rng.uniform(0.5, 0.8)
    elif kind == "dslr":
        W = rng.uniform(0.12, 0.15)
        H, D = W * rng.uniform(0.65, 0.8), W * rng.uniform(0.4, 0.55)
    else:
        W = rng.uniform(0.09, 0.13)
        H, D = W * rng.uniform(0.5, 0.7), W * rng.uniform(0.22, 0.4)
    parts = [rounded_box((W, H, D), D * rng.uniform(0.08, 0.35), "leather")]
    rl = H * rng.uniform(0.22, 0.33)
    ll = D * rng.uniform(0.15, 0.7)
    lx = W * rng.uniform(-0.1, 0.15)
    ly = 0.0
    if kind in ("dslr", "mirrorless"):
        rl, ll = H * rng.uniform(0.3, 0.42), D * rng.uniform(0.9, 2.2)
        lx = W * rng.uniform(0.0, 0.1)
        ly = -H * 0.05
    elif kind == "action":
        rl, ll = H * rng.uniform(0.2, 0.3), D * rng.uniform(0.08, 0.25)
        lx = W * rng.uniform(-0.25, 0.25)
    elif kind == "instant":
        rl, ll, ly = H * rng.uniform(0.18, 0.26), D * rng.uniform(0.2, 0.5), -H * rng.uniform(0.0, 0.15)
    n_rings = int(rng.integers(1, 5)) if kind in ("dslr", "mirrorless", "compact") else 1
    barrel = _lens_barrel(rng, rl, ll, n_rings, "metal")
    parts.append(transformed(barrel, rotation_x(np.pi / 2), (lx, ly, D / 2 - 0.003)))
    glass = revolve([rl * 0.78, rl * 0.78], [0, 0.002], 40, "glass")
    parts.append(transformed(glass, rotation_x(np.pi / 2), (lx, ly, D / 2 + ll - 0.0015)))
    if kind in ("dslr", "mirrorless") and rng.random() < 0.6:  # a lens hood
        hood = revolve([rl * 0.95, rl * 1.2, rl * 1.18], [0, ll * 0.25, ll * 0.27], 40, "leather")
        parts.append(transformed(hood, rotation_x(np.pi / 2), (lx, ly, D / 2 + ll - 0.004)))
    if kind == "dslr" or (kind == "mirrorless" and rng.random() < 0.5):   # prism hump
        ph = H * rng.uniform(0.15, 0.3)
        parts.append(rounded_box((W * rng.uniform(0.25, 0.35), ph * 2, D * rng.uniform(0.6, 0.9)), 0.004, "leather",
                                 centre=(lx, H / 2, 0)))
    elif kind in ("compact", "rangefinder") and rng.random() < 0.4:       # viewfinder bump
        parts.append(rounded_box((W * 0.3, H * 0.25, D * 0.6), 0.003, "leather", centre=(0, H / 2, 0)))
    if kind in ("dslr", "mirrorless", "compact") and rng.random() < 0.85:  # a hand grip
        gw = W * rng.uniform(0.12, 0.22)
        gd = D * (rng.uniform(0.4, 0.9) if kind == "dslr" else rng.uniform(0.2, 0.5))
        parts.append(rounded_box((gw, H * rng.uniform(0.75, 0.95), gd), min(gw, gd) * 0.4, "leather",
                                 centre=(-W / 2 + gw * 0.45, -H * 0.03, D / 2 + gd * 0.3)))
    if kind != "action":
        for k in range(int(rng.integers(1, 4))):                          # shutter and dials on top
            dr = W * rng.uniform(0.04, 0.08)
            parts.append(revolve([dr, dr], [H / 2 - 0.002, H / 2 + rng.uniform(0.003, 0.009)], 24, "metal"))
            parts[-1] = transformed(parts[-1], translation=(W * (0.35 - 0.15 * k), 0, D * rng.uniform(-0.2, 0.2)))
    if kind in ("compact", "instant", "rangefinder") and rng.random() < 0.6:  # a flash window
        parts.append(rounded_box((W * 0.2, H * 0.12, 0.004), 0.001, "glass",
                                 centre=(W * 0.3, H * 0.32, D / 2)))
    if kind == "rangefinder":
        for sx in (-0.35, 0.3):
            parts.append(rounded_box((W * 0.12, H * 0.14, 0.004), 0.001, "glass", centre=(W * sx, H * 0.3, D / 2)))
    if kind == "action" and rng.random() < 0.6:                           # a mount below
        parts.append(rounded_box((W * 0.3, H * 0.3, D * 0.5), 0.002, "metal", centre=(0, -H / 2, 0)))
    if kind == "instant":                                                 # the print slot's lip
        parts.append(rounded_box((W * 0.7, H * 0.06, D * 0.2), 0.002, "leather", centre=(0, -H * 0.45, D / 2)))
    internal = rounded_box((W * 0.4, H * 0.4, D * 0.4), 0.0, "leather", n_flat=2)
    return Model(parts, mats, tex), internal


def _remote(rng):
    kind = _kind(rng, {"tv": 0.4, "contoured": 0.2, "slim": 0.15, "fob": 0.1, "ac": 0.15})
    L = {"tv": (0.16, 0.24), "contoured": (0.16, 0.23), "slim": (0.12, 0.16), "fob": (0.05, 0.09),
         "ac": (0.13, 0.18)}[kind]
    L = rng.uniform(*L)
    W = L * rng.uniform(*{"tv": (0.2, 0.3), "contoured": (0.2, 0.3), "slim": (0.2, 0.28), "fob": (0.4, 0.6),
                          "ac": (0.3, 0.4)}[kind])
    T = W * rng.uniform(*{"tv": (0.35, 0.55), "contoured": (0.45, 0.7), "slim": (0.15, 0.25), "fob": (0.3, 0.45),
                          "ac": (0.3, 0.45)}[kind])
    tex = {}
    mats = [Material("case", _colour(rng, 0.05, 0.5)), Material("button", _colour(rng, 0.2, 0.9)),
            _textured("panel", "plastic", rng, tex, 0)]
    if kind == "contoured":                                   # width and thickness vary along the length
        n = int(rng.integers(14, 24))
        ys = np.linspace(-L / 2, L / 2, n)
        s = (ys + L / 2) / L
        wk = 1 - rng.uniform(0.1, 0.3) * np.sin(np.pi * np.clip((s - 0.2) / 0.5, 0, 1)) ** 2
        tk = 0.7 + 0.3 * np.sin(np.pi * (0.15 + 0.7 * s)) ** rng.uniform(0.5, 2)
        end = np.sqrt(np.clip(1 - ((np.abs(2 * s - 1) - 0.88) / 0.12).clip(0) ** 2, 0.3, 1))
        pw = rng.uniform(2.5, 5)
        sec = section_points(24, 1.0, pw)
        rings = np.stack([np.outer(W / 2 * wk * end, sec[:, 0]), np.repeat(ys[:, None], 24, 1),
                          np.outer(T / 2 * tk * end, sec[:, 1])], -1)
        parts = [loft(rings, "case")]
        top = T / 2 * tk
        face = lambda y: float(np.interp(y, ys, top))          # noqa: E731 - a local look-up
    else:
        bevel = T * rng.uniform(0.15, 0.49)
        if rng.random() < 0.6:
            parts = [rounded_slab(W, L, T, rng.uniform(2.5, 10.0), bevel, "case", n_around=int(rng.integers(40, 64)))]
        else:
            parts = [rounded_box((W, L, T), bevel, "case", n_flat=8, n_arc=4)]
        face = lambda y: T / 2                                 # noqa: E731
    rows = {"tv": (5, 10), "contoured": (4, 8), "slim": (1, 3), "fob": (1, 3), "ac": (2, 4)}[kind]
    rows, cols = int(rng.integers(*rows)), int(rng.integers(2, 4)) if kind != "fob" else 1
    if kind == "fob":
        cols = int(rng.integers(1, 3))
    rb = W * rng.uniform(0.06, 0.1) * (1.6 if kind == "fob" else 1)
    y_top = L * (0.3 if kind != "fob" else 0.2)
    span = L * (0.6 if kind in ("tv", "contoured") else 0.35)
    square = rng.random() < 0.35
    for i in range(rows):
        for j in range(cols):
            cx, cy = W * (j - (cols - 1) / 2) * (0.26 if cols > 1 else 0), y_top - span * i / max(rows, 1)
            if kind == "fob":
                cx = W * (j - (cols - 1) / 2) * 0.4
            cz = face(cy) - 0.001
            if square:
                parts.append(rounded_box((rb * 1.8, rb * 1.2, 0.006), 0.001, "button", centre=(cx, cy, cz)))
            else:
                b = revolve([rb, rb * 0.9], [0, 0.003], 12, "button")
                parts.append(transformed(b, rotation_x(np.pi / 2), (cx, cy, cz)))
    if kind in ("tv", "contoured", "slim") and rng.random() < 0.8:   # a round navigation pad
        pr = W * rng.uniform(0.16, 0.3)
        pad = revolve([pr, pr * 0.92], [0, rng.uniform(0.002, 0.005)], 32, "button")
        py = L * rng.uniform(0.32, 0.4) if kind != "slim" else L * 0.25
        parts.append(transformed(pad, rotation_x(np.pi / 2), (0, py, face(py) - 0.001)))
    if kind == "ac" or rng.random() < 0.2:                     # a display window
        parts.append(sheet((-W * 0.35, L * 0.22, face(L * 0.3) + 0.0003), (W * 0.7, 0, 0), (0, L * 0.18, 0), "panel"))
    if kind == "fob" and rng.random() < 0.7:                   # a key ring loop
        ang = np.linspace(0.3, 2 * np.pi - 0.3, 20)
        path = np.stack([W * 0.18 * np.sin(ang), L / 2 + W * 0.18 * (1 - np.cos(ang)) - 0.004, np.zeros_like(ang)], 1)
        parts.append(tube(path, 0.002, 0.002, "case", side=(0, 0, 1), n_around=8))
    if rng.random() < 0.5:
        parts.append(sheet((-W * 0.35, -L * 0.45, face(-L * 0.4) + 0.0003), (W * 0.7, 0, 0), (0, L * 0.1, 0), "panel"))
    internal = rounded_box((W * 0.3, L * 0.4, T * 0.25), 0.0, "case", n_flat=2)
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
    """Write one model in the ShapeNetCore.v2 layout under model_dir; returns the OBJ path. Every file
    gets its size and hash record; the stamp (``model_normalized.json``, listing them) is written last."""
    (model_dir / "models").mkdir(parents=True, exist_ok=True)
    (model_dir / "images").mkdir(exist_ok=True)
    files = []
    for name, img in model.textures.items():
        Image.fromarray((np.clip(img, 0, 1) * 255).astype(np.uint8)).save(model_dir / "images" / name, quality=90)
        files.append(f"images/{name}")
    write_mtl(model_dir / "models" / "model_normalized.mtl", model.materials)
    obj = model_dir / "models" / "model_normalized.obj"
    write_obj(obj, model.parts, "model_normalized.mtl")
    files += ["models/model_normalized.mtl", "models/model_normalized.obj"]
    for name in files:
        seal(model_dir / name)
    allv = np.concatenate([p.vertices for p in model.parts])
    lo, hi = allv.min(axis=0), allv.max(axis=0)
    write_verified(_stamp(model_dir), json.dumps(
        {"min": lo.tolist(), "max": hi.tolist(), "centroid": allv.mean(axis=0).tolist(),
         "numVertices": int(len(allv)), "generator": f"obman-gen procedural v{GENERATOR_VERSION}",
         "files": files}).encode())
    return obj


def _stamp(model_dir: Path) -> Path:
    return model_dir / "models" / "model_normalized.json"


def _is_intact(model_dir: Path) -> bool:
    """Whether model_dir holds a model of this generator version whose files all match their records;
    a damaged one is reported in one line (and then rewritten by the caller)."""
    stamp = _stamp(model_dir)
    if not stamp.is_file():
        return False
    try:
        meta = json.loads(read_verified(stamp))
        if meta.get("generator") != f"obman-gen procedural v{GENERATOR_VERSION}":
            return False
        for name in meta["files"]:
            read_verified(model_dir / name)
    except CorruptProduct as error:
        warn_rebuilding(error)
        return False
    except (FileNotFoundError, ValueError, KeyError, TypeError):
        return False
    return True


def write_procedural_shapenet(root: Path, categories, per_class: int, seed: int,
                              primitives=()) -> list[Path]:
    """Write per_class models of each category (and each primitive) under root; returns OBJ paths.

    Model k of a category depends only on (seed, category, k): any subset can be rebuilt alone.
    A model folder already holding it, from the same generator version and with every file matching its
    size and hash record, is kept as is; a damaged or partly written one is written again.
    """
    root = Path(root)
    written = []
    for category in list(categories) + list(primitives):
        folder = root / class_folder(category)
        for k in range(per_class):
            model_dir = folder / model_id(category, k, seed)
            if not _is_intact(model_dir):
                write_model(model_dir, build_model(category, stage_rng(seed, "objects.procedural", category, k)))
            written.append(model_dir / "models" / "model_normalized.obj")
    return written
