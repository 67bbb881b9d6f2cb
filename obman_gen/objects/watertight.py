"""Watertighting: any triangle soup -> one closed 2-manifold (manifold3d), with its error.

The rule (documented for users of the catalog): the watertight solid is the union of
  - every point within `offset` of the raw surface (this thickens open sheets, thin blades and
    walls, so nothing thin is lost),
  - every point the raw mesh encloses, by the generalized winding number of its repaired closed
    parts (winding.py: welded, duplicate faces dropped, patches oriented by their majority; a part
    is closed when its holes are small against its size): the filled interior of a closed part,
    even a polygon soup, one with flipped faces or with holes wider than `hole_close` (a scan), and
    the wall material only of a double-walled hollow body, and
  - crevices, gaps between parts and pockets narrower than about 2 `hole_close`, and holes narrower
    than about `hole_close` (closed, whatever the winding number).
So the watertight surface lies `offset` outside the raw surface, in the same frame and units
as the vertices passed in; an open part (a bowl's zero-thickness wall, a label) becomes a shell of
thickness 2 offset. It is computed on a regular grid of spacing h = 1.67 offset, as the
zero level set of (exact distance - offset) near the surface and +-h elsewhere, extracted by
marching cubes, checked and simplified by manifold3d, and its vertices finally moved onto the
exact offset surface along the distance gradient. Nodes farther than hole_close from the surface
form regions (6-connected); a region the grid border reaches is outside and an enclosed one inside,
unless the winding number says otherwise (an enclosed cavity it does not enclose, reaching farther
than hole_close + h from the surface, is outside; what a closed part encloses through its holes is
inside: see `_outside_far`). The outside then grows back towards the surface, never through the
band within offset + h/4 of the surface (its thickness 2 offset + h/2 = 1.7 h exceeds h, so a
digital plane of it has no 6-tunnels) nor into enclosed nodes. Every distance is exact (point to
triangle, an AABB tree); random surface samples only pick the grid nodes near the surface that get
one, and the points of the Hausdorff measurement.

Flat triangles bridging the offset's concave creases (up to ~0.5 h beyond it, where parts or
walls meet) are split along the edges across them, onto the offset (`crease_splits` passes).
Known limits: crevices and gaps between parts narrower than about 2 hole_close are filled; a
hole in a closed part is capped about flat (along the winding number's 0.5 level), so the cap lies
up to about the hole's radius from the raw surface, but near the hole's fan patch (winding.py
`caps`), which stands in for the missing surface in the Hausdorff distance (`capped_hole_m` is the
widest such hole). Parts that do not touch stay separate components of the one closed mesh (`parts`).

The reported Hausdorff distance is symmetric between the watertight solid and the raw surface:
the larger of (a) the farthest watertight surface sample from the raw mesh (its closed parts'
holes patched) and (b) the farthest raw surface sample from the watertight solid (0 inside it:
internal, duplicate and covered faces are hidden by construction, and the surface-to-surface
distance of an internal face says nothing about what the renderer shows). Since the watertight
surface is the offset surface, (a) is at least `offset`; (b) catches raw geometry the solid failed
to cover. The share of raw samples (the first `hidden_samples`) lying deeper than offset + h inside
the solid (internal or covered faces) is `hidden_fraction`.
`raw_volume_m3` is the volume the raw mesh encloses and `filled_fraction` the share of it inside
the solid, both from points spread evenly in the closed parts' bounding box (the catalog rejects a
solid that holds less than 90% as a `shell`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import igl
import manifold3d
import numpy as np
from scipy import ndimage
from skimage import measure

from obman_gen.errors import ObmanError
from obman_gen.objects.distance import SurfaceDistance, face_areas, sample_surface
from obman_gen.objects.winding import EnclosingSurface, unique_rows


class WatertightError(ObmanError):
    """A mesh that cannot be made into a usable solid; `kind`: degenerate, flat, too_large, failed."""

    def __init__(self, message: str, kind: str):
        super().__init__(message)
        self.kind = kind


@dataclass(frozen=True)
class WatertightParams:
    offset_m: float = 0.0006        # thickening of the raw surface
    spacing_ratio: float = 1.67     # grid spacing h / offset (2 already lets sheets leak: keep it)
    hole_close_m: float = 0.0012    # holes narrower than about this are capped
    simplify_m: float = 0.0001      # manifold3d simplification tolerance (and of the crease splits)
    crease_splits: int = 2          # passes of splitting edges that bridge the offset's concave creases
    samples_per_cell: float = 3.0   # raw surface samples per h^2 of area
    hausdorff_samples: int = 20000  # samples per side for the reported Hausdorff distance
    hidden_samples: int = 4000      # of the raw ones, for hidden_fraction
    max_grid_nodes: int = 60_000_000
    min_thickness_m: float = 1e-5   # flatter than this (smallest principal extent) = flat mesh
    max_hole_ratio: float = 0.2     # a part whose holes span at most this share of its size is closed
    enclosed_samples: int = 4000    # points spread in the raw bounding box to measure what it encloses

    @property
    def spacing_m(self) -> float:
        return self.offset_m * self.spacing_ratio


@dataclass
class WatertightMesh:
    vertices: np.ndarray            # (V, 3) float64
    faces: np.ndarray               # (F, 3) int64, outward oriented
    volume_m3: float
    com: np.ndarray                 # centre of mass (uniform density)
    max_radius_m: float             # largest distance from com to a vertex
    parts: int                      # connected components of the watertight mesh
    hausdorff_m: float
    wt_to_raw_m: float
    raw_to_wt_m: float
    hidden_fraction: float
    grid_spacing_m: float
    grid_nodes: int
    raw_volume_m3: float = 0.0      # volume the raw mesh encloses (winding number, see winding.py)
    capped_hole_m: float = 0.0      # widest hole of a closed part the solid caps (its loop's diameter)
    filled_fraction: float = 1.0    # share of the points the raw mesh encloses that the solid contains


def _check_solid_input(vertices: np.ndarray, faces: np.ndarray, p: WatertightParams) -> np.ndarray:
    """Reject flat or degenerate meshes; return the faces with non-zero area."""
    if not np.isfinite(vertices).all():
        raise WatertightError("vertices contain NaN or infinite values; repair the mesh", "nan")
    areas = face_areas(vertices, faces)
    keep = areas > 0
    if not keep.any():
        raise WatertightError("every face has zero area (degenerate mesh); replace the model",
                              "degenerate")
    used = vertices[np.unique(faces[keep])]
    centred = used - used.mean(axis=0)
    axes = np.linalg.svd(centred, full_matrices=False)[2]
    extents = np.ptp(centred @ axes.T, axis=0)
    if extents.min() < p.min_thickness_m:
        raise WatertightError(f"flat mesh: all vertices lie within {extents.min() * 1e3:.4g} mm of a "
                              f"plane (extents {', '.join(f'{e * 1e3:.3g}' for e in extents)} mm), so it "
                              "has no volume to grasp; remove the model or give it thickness", "flat")
    return faces[keep]


def _outside_far(far: np.ndarray, deep: np.ndarray, free: np.ndarray, lo: np.ndarray, h: float,
                 surface: EnclosingSurface) -> tuple[np.ndarray, np.ndarray]:
    """Which far nodes (farther than hole_close from the raw surface) are outside the solid, and
    which free nodes (beyond the offset) the closed parts enclose through their holes.

    A region of far nodes the grid border reaches is outside, and an enclosed one inside, except
    where the winding number of the repaired raw surface says otherwise: an enclosed region that
    neither its closed parts nor all its faces enclose (the cavity of a hollow body: its inner wall
    faces the cavity) is outside if it reaches farther than hole_close + h from the surface
    (`deep`; narrower pockets between parts stay filled, like crevices), and the far nodes that a
    closed part with holes encloses (reached from the border through holes wider than hole_close)
    are inside. Each region's winding number
    is read at up to 9 of its nodes (it is nearly an integer away from holes), and at every free
    node near a hole; the growth of the outside back towards the surface must not enter the
    enclosed nodes returned (no dents through holes).
    """
    labels, _ = ndimage.label(far)
    border = np.unique(np.concatenate([labels[[0, -1]].ravel(), labels[:, [0, -1]].ravel(),
                                       labels[:, :, [0, -1]].ravel()]))
    is_outside = np.zeros(labels.max() + 1, dtype=bool)
    is_outside[border[border > 0]] = True
    enclosed = [lab for lab in range(1, len(is_outside)) if not is_outside[lab]]
    if enclosed:
        enclosed = [lab for lab, d in zip(enclosed, ndimage.maximum(deep, labels, enclosed)) if d]
    picks = _region_picks(labels, enclosed)
    holes = _HoleQueries(is_outside[labels], free, lo, h, surface) if surface.holes else None
    # One query of the closed parts: the enclosed regions' picks, then the holes' nodes.
    points = [np.zeros((0, 3), dtype=np.int64), *picks] + (holes.points() if holes else [])
    w = surface.winding(lo + np.concatenate(points) * h)
    n_picks = sum(len(p) for p in picks)
    hollow = [lab for lab, m in zip(enclosed, _medians(w[:n_picks], picks)) if m < 0.5]
    if hollow:   # not enclosed by the closed parts; outside unless every face's winding number says in
        hollow_picks = _region_picks(labels, hollow)
        w_all = surface.winding(lo + np.concatenate(hollow_picks) * h, closed_only=False)
        is_outside[hollow] = _medians(w_all, hollow_picks) < 0.5
    outside = is_outside[labels]
    if holes is None:
        return outside, np.zeros(far.shape, dtype=bool)
    inside = holes.enclosed(w[n_picks:], far.shape)
    return outside & ~inside, inside


def _region_picks(labels: np.ndarray, regions) -> list[np.ndarray]:
    """Up to 9 nodes (evenly spread in index order) of each labelled region, as (n, 3) indices."""
    slices = ndimage.find_objects(labels)
    picks = []
    for lab in regions:
        sl = slices[lab - 1]
        nodes = np.argwhere(labels[sl] == lab)
        picks.append(nodes[np.linspace(0, len(nodes) - 1, min(len(nodes), 9)).astype(int)]
                     + np.array([s.start for s in sl]))
    return picks


def _medians(values: np.ndarray, picks: list[np.ndarray]) -> np.ndarray:
    """Median of consecutive runs of values, one run per entry of picks (of its length)."""
    if not picks:
        return np.zeros(0)
    return np.array([np.median(run) for run in np.split(values, np.cumsum([len(p) for p in picks])[:-1])])


class _HoleQueries:
    """Where the closed parts may enclose nodes the border reaches through their holes: every free
    node within 1.5 radii + 2 h of a hole, and up to 9 nodes of each region of the border-reached
    far nodes elsewhere in the closed parts' bounding box (one value per region there)."""

    def __init__(self, outside: np.ndarray, free: np.ndarray, lo: np.ndarray, h: float,
                 surface: EnclosingSurface):
        shape = np.array(outside.shape)
        i0 = np.maximum(np.floor((surface.closed_bounds[0] - lo) / h).astype(int) - 1, 0)
        i1 = np.minimum(np.ceil((surface.closed_bounds[1] - lo) / h).astype(int) + 2, shape)
        self.box, self.i0 = tuple(slice(a, b) for a, b in zip(i0, i1)), i0
        sub = outside[self.box]
        near = np.zeros(sub.shape, dtype=bool)
        for hole in surface.holes:
            reach = 1.5 * hole.radius + 2 * h
            c0 = np.maximum(np.floor((hole.centre - reach - lo) / h).astype(int) - i0, 0)
            c1 = np.minimum(np.ceil((hole.centre + reach - lo) / h).astype(int) + 1 - i0, sub.shape)
            if (c1 <= c0).any():
                continue
            grids = np.meshgrid(*[np.arange(a, b) for a, b in zip(c0, c1)], indexing="ij")
            pos = lo + (np.stack(grids, -1) + i0) * h
            near[tuple(slice(a, b) for a, b in zip(c0, c1))] |= np.linalg.norm(pos - hole.centre, axis=-1) <= reach
        near &= free[self.box]
        self.near = np.nonzero(near)
        self.labels, self.n = ndimage.label(sub & ~near)
        self.picks = _region_picks(self.labels, range(1, self.n + 1))

    def points(self) -> list[np.ndarray]:
        """Grid indices to query, in order: the near-hole nodes, then each region's picks."""
        return [np.stack(self.near, 1) + self.i0] + [p + self.i0 for p in self.picks]

    def enclosed(self, w: np.ndarray, shape) -> np.ndarray:
        """Nodes the closed parts enclose, from the winding numbers at points()."""
        inside = np.zeros(self.labels.shape, dtype=bool)
        n_near = len(self.near[0])
        inside[self.near] = w[:n_near] > 0.5
        if self.n:
            region_inside = np.zeros(self.n + 1, dtype=bool)
            region_inside[1:] = _medians(w[n_near:], self.picks) > 0.5
            inside |= region_inside[self.labels]
        out = np.zeros(shape, dtype=bool)
        out[self.box] = inside
        return out


def _blocked_nonzero(mask: np.ndarray, b: int = 8) -> tuple[np.ndarray, ...]:
    """np.nonzero(mask) of a 3-D array, ordered block by block (b^3 nodes) instead of row by row:
    queries of the AABB tree in that order reuse its cache (~8% faster than rows)."""
    shape = np.array(mask.shape)
    blocks = -(-shape // b)
    padded = np.zeros(blocks * b, dtype=bool)
    padded[:shape[0], :shape[1], :shape[2]] = mask
    blocked = padded.reshape(blocks[0], b, blocks[1], b, blocks[2], b).transpose(0, 2, 4, 1, 3, 5)
    bi, bj, bk, i, j, k = np.nonzero(blocked)
    return bi * b + i, bj * b + j, bk * b + k


def _grid_field(vertices, faces, rng, p: WatertightParams):
    """Signed field on the grid (negative inside), its origin and spacing, and the raw distance."""
    h = p.spacing_m
    r = p.offset_m
    pad = r + p.hole_close_m + 3 * h
    used = vertices[np.unique(faces)]                 # stray unreferenced vertices do not count
    lo = used.min(axis=0) - pad
    shape = np.ceil((used.max(axis=0) + pad - lo) / h).astype(int) + 1
    n_nodes = int(np.prod(shape))
    if n_nodes > p.max_grid_nodes:
        size = np.ptp(used, axis=0)
        raise WatertightError(f"scaled size {size[0]:.3g} x {size[1]:.3g} x {size[2]:.3g} m needs "
                              f"{n_nodes} grid nodes (limit {p.max_grid_nodes}); is the model unit-"
                              "normalised and objects.scale right?", "too_large")
    area = face_areas(vertices, faces).sum()
    n_samples = int(min(max(area * p.samples_per_cell / h ** 2, 1000), 4_000_000))
    samples = np.concatenate([sample_surface(vertices, faces, n_samples, rng)[0], vertices[faces].mean(axis=1)])
    dist = SurfaceDistance(vertices, faces)

    # Nodes near the surface (within 2 cells of a cell holding a sample or a face centroid) get
    # their exact distance; the others count as farther than hole_close + h.
    cells = np.rint((samples - lo) / h).astype(np.int64)
    near = np.zeros(shape, dtype=bool)
    near[cells[:, 0], cells[:, 1], cells[:, 2]] = True
    band = ndimage.binary_dilation(near, structure=ndimage.generate_binary_structure(3, 2), iterations=2)
    idx = _blocked_nonzero(band)
    ud = dist.exact(lo + np.stack(idx, axis=1) * h)
    surface = EnclosingSurface(vertices, faces, p.max_hole_ratio, p.enclosed_samples)
    field = np.full(shape, h, dtype=np.float32)
    field[idx] = np.minimum(ud - r, h)

    # Outside = reachable from the grid border through nodes farther than hole_close from the
    # surface, grown back towards the surface through free nodes (never through the offset band).
    far = np.ones(shape, dtype=bool)
    far[idx] = ud > p.hole_close_m
    deep = np.ones(shape, dtype=bool)
    deep[idx] = ud > p.hole_close_m + h
    outside, enclosed = _outside_far(far, deep, field > 0, lo, h, surface)
    # The growth (6-connected) is blocked by the band within offset + h / 4 of the surface, which
    # is thicker than h and so has no 6-tunnels; one last step then reaches the outer nodes of
    # that band. Enclosed nodes get -h; marching cubes interpolates the exact values elsewhere.
    steps = int(math.ceil(math.sqrt(3.0) * p.hole_close_m / h)) + 1
    outside = ndimage.binary_dilation(outside, iterations=steps, mask=(field > 0.25 * h) & ~enclosed)
    outside |= ndimage.binary_dilation(outside) & (field > 0) & ~enclosed
    field[(field > 0) & ~outside] = -h
    return field, lo, h, dist, surface


def _project_to_offset(verts: np.ndarray, dist: SurfaceDistance, r: float, h: float) -> tuple[np.ndarray, np.ndarray]:
    """Move vertices onto the offset surface along the distance gradient.

    Marching cubes interpolates linearly along grid edges, but the unsigned distance is V-shaped
    across the raw surface, so vertices land up to ~h/3 inside (and simplification moves them a
    little more); one gradient step makes them exact for locally flat surfaces. Vertices far from
    the offset surface (caps over holes and crevices) are left where they are. The connectivity is
    unchanged, so the mesh stays a closed 2-manifold. Returns the vertices and which were moved.
    """
    d, cp = dist.closest(verts)
    move = (np.abs(d - r) < 0.5 * h) & (d > 1e-9)
    g = (verts[move] - cp[move]) / d[move, None]
    out = verts.copy()
    out[move] = cp[move] + g * r
    return out, move


def _split_bridging_edges(verts: np.ndarray, faces: np.ndarray, on_offset: np.ndarray, dist: SurfaceDistance,
                          r: float, tol: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Split every edge between two vertices on the offset surface whose midpoint lies more than tol
    beyond it (flat triangles bridging the offset's concave creases, where parts or walls meet) at
    that midpoint moved onto the offset; a face with 1, 2 or 3 split edges becomes 2, 3 or 4 faces of
    the same orientation, so the mesh stays a closed 2-manifold. Returns vertices, faces, on_offset."""
    corners = np.stack([faces, np.roll(faces, -1, axis=1)], axis=-1).reshape(-1, 2)  # edge k: (f[k], f[k+1])
    _, edge, _ = unique_rows(np.sort(corners, axis=1))
    ends = np.zeros((edge.max() + 1, 2), dtype=np.int64)
    ends[edge] = corners
    candidate = np.flatnonzero(on_offset[ends].all(axis=1))
    mid = verts[ends[candidate]].mean(axis=1)
    d, cp = dist.closest(mid)
    split = d > r + tol
    if not split.any():
        return verts, faces, on_offset
    new_index = np.full(len(ends), -1)
    new_index[candidate[split]] = len(verts) + np.arange(split.sum())
    moved = cp[split] + (mid[split] - cp[split]) / d[split, None] * r
    m = new_index[edge].reshape(-1, 3)                  # new vertex on edge k of each face, or -1
    v0, v1, v2 = faces.T
    m0, m1, m2 = m.T
    out = [faces[(m < 0).all(axis=1)]]
    for k in range(3):                                  # rotated so that the split edges come first
        a, b, c = np.roll(faces, -k, axis=1).T
        ma, mb, mc = np.roll(m, -k, axis=1).T
        one = (ma >= 0) & (mb < 0) & (mc < 0)
        out += [np.stack([a, ma, c], 1)[one], np.stack([ma, b, c], 1)[one]]
        two = (ma >= 0) & (mb >= 0) & (mc < 0)
        out += [np.stack([ma, b, mb], 1)[two], np.stack([a, ma, mb], 1)[two], np.stack([a, mb, c], 1)[two]]
    three = (m >= 0).all(axis=1)
    out += [np.stack(t, 1)[three] for t in ((v0, m0, m2), (m0, v1, m1), (m2, m1, v2), (m0, m1, m2))]
    return (np.concatenate([verts, moved]), np.concatenate(out),
            np.concatenate([on_offset, np.ones(len(moved), dtype=bool)]))


def _manifold_from_field(field: np.ndarray, lo: np.ndarray, h: float, p: WatertightParams):
    verts, faces, _, _ = measure.marching_cubes(field, level=0.0, spacing=(h, h, h),
                                                allow_degenerate=False)
    mesh = manifold3d.Mesh(vert_properties=np.ascontiguousarray(verts + lo, dtype=np.float32),
                           tri_verts=np.ascontiguousarray(faces, dtype=np.uint32))
    solid = manifold3d.Manifold(mesh)
    if solid.status() != manifold3d.Error.NoError:
        raise WatertightError(f"marching cubes gave a non-manifold surface ({solid.status()}); "
                              "report this mesh as a bug", "failed")
    if solid.volume() < 0:
        solid = manifold3d.Manifold(manifold3d.Mesh(
            vert_properties=mesh.vert_properties, tri_verts=np.ascontiguousarray(faces[:, ::-1], np.uint32)))
    return solid.simplify(p.simplify_m)


def mass_properties(vertices: np.ndarray, faces: np.ndarray) -> tuple[float, np.ndarray]:
    """Volume and centre of mass of a closed, outward-oriented triangle mesh (uniform density)."""
    a, b, c = (vertices[faces[:, i]] for i in range(3))
    vol6 = np.einsum("ij,ij->i", a, np.cross(b, c))
    volume = vol6.sum() / 6.0
    com = (vol6[:, None] * (a + b + c)).sum(axis=0) / (24.0 * volume)
    return float(volume), com


def make_watertight(vertices: np.ndarray, faces: np.ndarray, rng: np.random.Generator,
                    params: WatertightParams = WatertightParams()) -> WatertightMesh:
    """Watertight solid of a raw triangle mesh (metres), in the same frame; see the module doc."""
    vertices = np.asarray(vertices, dtype=np.float64)
    faces = _check_solid_input(vertices, np.asarray(faces, dtype=np.int64), params)
    field, lo, h, raw_dist, surface = _grid_field(vertices, faces, rng, params)
    solid = _manifold_from_field(field, lo, h, params)
    out = solid.to_mesh64()
    wv, on_offset = _project_to_offset(np.asarray(out.vert_properties, dtype=np.float64)[:, :3], raw_dist,
                                       params.offset_m, h)
    wf = np.asarray(out.tri_verts, dtype=np.int64)
    for _ in range(params.crease_splits):
        wv, wf, on_offset = _split_bridging_edges(wv, wf, on_offset, raw_dist, params.offset_m, params.simplify_m)
    volume, com = mass_properties(wv, wf)
    if not volume > 0:
        raise WatertightError("watertight solid has no volume; the mesh is degenerate: replace it",
                              "degenerate")

    # Symmetric Hausdorff between the watertight solid and the raw surface (see module doc).
    n = params.hausdorff_samples
    wt_pts, _ = sample_surface(wv, wf, n, rng)
    to_raw = raw_dist.exact(wt_pts)
    if len(surface.caps):                                      # caps over holes: to the hole's fan patch
        fan = surface.caps.reshape(-1, 3)
        to_raw = np.minimum(to_raw, SurfaceDistance(fan, np.arange(len(fan)).reshape(-1, 3)).exact(wt_pts))
    wt_to_raw = float(to_raw.max())
    wt_dist = SurfaceDistance(wv, wf)
    raw_pts, _ = sample_surface(vertices, faces, n, rng)
    outside = ndimage.map_coordinates(field, ((raw_pts - lo) / h).T, order=1, mode="nearest") > 0
    raw_to_wt = float(wt_dist.exact(raw_pts[outside]).max()) if outside.any() else 0.0
    # Deeper than offset + h = hidden; measured on the first hidden_samples (deep queries cost most).
    m = min(params.hidden_samples, n)
    hidden = ~outside[:m]
    hidden[hidden] = wt_dist.exact(raw_pts[:m][hidden]) > params.offset_m + h
    raw_volume, filled = enclosed_volume(surface, wv, wf)
    return WatertightMesh(
        vertices=wv, faces=wf, volume_m3=volume, com=com,
        max_radius_m=float(np.linalg.norm(wv - com, axis=1).max()),
        parts=len(solid.decompose()),
        hausdorff_m=max(wt_to_raw, raw_to_wt), wt_to_raw_m=wt_to_raw, raw_to_wt_m=raw_to_wt,
        hidden_fraction=float(hidden.mean()), grid_spacing_m=h, grid_nodes=int(field.size),
        raw_volume_m3=raw_volume, filled_fraction=filled,
        capped_hole_m=2 * max((hole.radius for hole in surface.holes), default=0.0))


def enclosed_volume(surface: EnclosingSurface, vertices: np.ndarray, faces: np.ndarray) -> tuple[float, float]:
    """Volume the raw surface encloses, and the share of it inside the closed mesh (vertices, faces),
    from the surface's evenly spread points in the bounding box of its closed parts."""
    inside = surface.enclosed_samples()
    if not len(inside):
        return 0.0, 1.0
    lo, hi = surface.closed_bounds
    held = np.abs(igl.fast_winding_number(vertices, np.ascontiguousarray(faces), inside)) > 0.5
    return float(np.prod(hi - lo) * len(inside) / len(surface.volume_points)), float(held.mean())
