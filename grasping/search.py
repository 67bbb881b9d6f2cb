"""GraspIt-style grasp search: candidate wrist poses, approach to contact, close, anneal.

1. Candidates: a surface point drawn by area with its outward normal m; the palm faces it (palm
   normal -> -m) at a stand-off, rolled uniformly about m; a pre-shape (fingers nearly open, drawn
   abduction and thumb opposition, or drawn from the hand's pose PCA).
2. Approach to contact: the hand moves along -m by conservative advancement (FCL distance is a safe
   step for a translation) until some part is within the contact threshold.
3. Close: chain by chain (index, middle, ring, pinky, thumb) the flexion DOF move at their speeds;
   when a moving link collides (with the object or with another finger) the step is bisected until
   the link is within the contact threshold, the DOF up to that link stop and the distal ones go on,
   as GraspIt's autoGrasp.
4. Quality: contacts, GraspIt's epsilon/volume, ObMan's G; rejected if the skinned hand penetrates the
   object deeper than the bound or a distal joint is flexed beyond ObMan's 94 deg.
5. Refinement: the best candidates are annealed (Metropolis on -G with a small contact-count term)
   over wrist pose and pre-shape; every step re-runs approach and close.
6. Squeeze (each kept grasp): closing goes on past the surface, as a grasp holds by pressing in: the
   same chain-by-chain closing, but a link stops when its vertices reach ``squeeze_mm`` inside the
   object (instead of at first contact), at a joint limit or on another finger; then re-scored. The
   squeezed grasp replaces the touching one when it is still valid, within the bound and no part lost
   its contact (else a squeeze to half the depth is tried).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import fcl
import numpy as np

from .contacts import find_contacts
from .hand import CHAIN_JOINTS, RigidHand
from .objects import GraspObject
from .quality import grasp_score, grasp_wrench_quality
from .rotations import axis_rotation, frame_from_z_x, random_rotation_small

CLOSE_ORDER = (0, 1, 3, 2, 4)  # index, middle, ring, pinky, thumb (indices into CHAINS)
PRECISION_SHARE = 0.25
MIN_APPROACH_STEP_M = 0.002
SQUEEZE_BOUND_SHARE = 0.75  # the squeeze's target depth stays below this share of max_penetration_mm
TRAVEL_SLACK_M = 1e-9  # added to a step's length in the approach's distance bounds (rounding; far above it)
ALTERNATIVES = 3  # an annealed chain's next-best valid grasps tried (after the chains' best) when one is refused


@dataclass(frozen=True)
class SearchParams:
    """The recipe's grasp keys (attribute names of the recipe's GraspConfig) and the search's own knobs."""
    keep: int = 2
    mu: float = 0.4
    contact_mm: float = 0.2
    merge_mm: float = 3.0
    max_penetration_mm: float = 2.0
    max_distal_flex_deg: float = 94.0
    palm_gamma: float = 3.0
    candidates: int = 64
    anneal_steps: int = 30
    refine: int = 0                 # candidates annealed; 0 = 2 * keep
    rounds: int = 5                 # rounds of ``candidates`` at most, while fewer than ``keep`` grasps are kept
    close_step_deg: float = 4.0     # closing step of a chain's DOF ...
    close_step_mm: float = 4.0      # ... and at most this travel of its farthest point (thin objects)
    anneal_rot_deg: float = 6.0
    anneal_shift_mm: float = 4.0
    anneal_dof_deg: float = 6.0
    anneal_t0: float = 0.2
    squeeze_mm: float = 1.5         # depth each closing link presses into the object (0: no squeeze)

    @classmethod
    def from_config(cls, cfg, **overrides) -> SearchParams:
        """Take every field present on ``cfg`` (e.g. the recipe's frozen GraspConfig) by name."""
        names = [f for f in cls.__dataclass_fields__]
        values = {n: getattr(cfg, n) for n in names if hasattr(cfg, n)}
        values.update(overrides)
        return cls(**values)


@dataclass
class HandState:
    """Wrist orientation, pre-approach translation and pre-shape: what annealing perturbs."""
    R: np.ndarray
    trans: np.ndarray
    q: np.ndarray


@dataclass
class Grasp:
    R: np.ndarray
    trans: np.ndarray
    q: np.ndarray
    contacts: list
    epsilon: float
    volume: float
    n_parts: int
    palm_contact: bool
    G: float
    max_penetration_m: float
    distal_flex_deg: float
    valid: bool
    reason: str
    candidate: int = -1
    step: int = -1
    outside: float = 1.0  # how far the wrench hull misses the origin (0 when force closure)
    squeezed: bool = False
    alternative: bool = False  # one of a chain's next-best grasps (not its best): offered after a refusal
    checks: dict = field(default_factory=dict)  # what an ``accept`` check of GraspSearch.run recorded
    check_cpu_seconds: float = 0.0  # the CPU time that check took


@dataclass
class SearchResult:
    grasps: list                     # kept, sorted by G (best first)
    evaluated: list = field(default_factory=list)  # one stats row per evaluated hand pose
    seconds: float = 0.0             # wall clock
    cpu_seconds: float = 0.0         # this process's CPU time (one core; robust to a busy machine)
    squeeze_cpu_seconds: float = 0.0  # the part of cpu_seconds spent squeezing the kept grasps
    accept_cpu_seconds: float = 0.0   # the part spent in the ``accept`` check (e.g. physics)
    refused: list = field(default_factory=list)  # grasps the ``accept`` check refused, in the order tried


class GraspSearch:
    def __init__(self, hand: RigidHand, obj: GraspObject, params: SearchParams, pca=None):
        self.hand = hand
        self.obj = obj
        self.p = params
        self.pca = pca  # optional (components (K,45) rows, mean (45,)) for pre-shapes
        self.contact_m = params.contact_mm * 1e-3
        self._creq = fcl.CollisionRequest()
        self._cres = fcl.CollisionResult()  # reused: only collide's return value is read (see _hits_hand)
        self._dreq = fcl.DistanceRequest()
        self.lo, self.hi = hand.limits[:, 0], hand.limits[:, 1]
        self.speeds = hand.close_speeds()
        self.pairs_of = {j: [(a if b == j else b) for a, b in hand.self_pairs if j in (a, b)] for j in range(16)}
        self._closing = [self._closing_steps(c) for c in range(len(CHAIN_JOINTS))]

    def _closing_steps(self, c: int) -> dict:
        """:meth:`close`'s step of chain ``c`` by its first moving flexion DOF (1-3): the DOF increment
        (20,) and how many bisections a step that collides gets."""
        out = {}
        for active in (1, 2, 3):
            lever = self.hand.lever[CHAIN_JOINTS[c][active - 1]]
            # at most ``close_step_mm`` of travel for the farthest point of the moving links
            step = min(math.radians(self.p.close_step_deg), self.p.close_step_mm * 1e-3 / lever)
            dq = np.zeros(20)
            dq[4 * c: 4 * c + 4][active:] = step * self.speeds[active:]
            travel = step * lever
            out[active] = dq, max(1, math.ceil(math.log2(max(travel / (0.5 * self.contact_m), 1.0))))
        return out

    # ---- collision helpers ------------------------------------------------------------------
    def _hits_object(self, j: int) -> bool:
        if fcl.collide(self.hand.fcl_objects[j], self.obj.fcl_object, self._creq, self._cres):
            self._cres.contacts.clear()
            return True
        return False

    def _hits_hand(self, j: int) -> bool:
        """Whether part ``j`` collides with a part it is paired with. One CollisionResult serves every
        call (collide appends a contact to it on a hit: cleared), a plain loop: half the cost of ``any``
        over fresh results, as this runs ~250 times per evaluated pose."""
        part, objs, req, res = self.hand.fcl_objects[j], self.hand.fcl_objects, self._creq, self._cres
        for k in self.pairs_of[j]:
            if fcl.collide(part, objs[k], req, res):
                res.contacts.clear()
                return True
        return False

    def _hand_min_distance(self, T: np.ndarray, known: np.ndarray, enough: float) -> float:
        """Distance from the hand (parts set to ``T``) to the object. Parts are visited by a lower bound
        on their distance (nearest surface sample minus the sample gap minus the part's bounding
        radius) and skipped once the bound exceeds the best distance so far.

        ``known`` (16,) holds a lower bound on each part's distance, updated here with the distances FCL
        measures (the approach lowers it by each translation: a distance shrinks by at most the step); a
        part whose ``known`` is not below the best so far is not measured, as its distance could not
        lower the best: the result is the same as measuring it. Once the best is ``enough`` or less the
        rest are not measured either: the caller asks no more (the value returned is then an upper bound)."""
        centres = np.einsum("jab,jb->ja", T[:, :3, :3], self.hand.part_centres) + T[:, :3, 3]
        gap, _ = self.obj.tree.query(centres)
        bound = gap - self.obj.sample_gap - self.hand.part_radii
        best = np.inf
        for j in np.argsort(bound):
            if bound[j] >= best:
                break
            if known[j] >= best:
                continue
            known[j] = fcl.distance(self.hand.fcl_objects[j], self.obj.fcl_object, self._dreq, fcl.DistanceResult())
            best = min(best, known[j])
            if best <= enough:
                break
        return best

    # ---- candidates ---------------------------------------------------------------------------
    def preshape(self, rng: np.random.Generator) -> np.ndarray:
        """Pre-grasp DOF. Most draws are open hands (power grasps: the palm meets the object first, as
        ObMan's score favours); a share are half-closed (precision grasps: fingertips first)."""
        precision = rng.random() < PRECISION_SHARE
        if self.pca is not None:
            comps, mean = self.pca
            q = self.hand.dofs_from_pose45(mean + rng.normal(size=len(comps)) @ comps)
            q.reshape(5, 4)[:4, 1:] *= 0.5 if precision else 0.0
        else:
            q = np.zeros(20)
            q.reshape(5, 4)[:4, 0] = self.hand.spread_sign[:4] * rng.uniform(0.0, 0.25)
            flex = (0.1, 0.45) if precision else (-0.1, 0.1)
            q.reshape(5, 4)[:4, 1:] = rng.uniform(*flex, (4, 3))
            opp = (0.2, 0.7) if precision else (-0.15, 0.2)
            q[16:20] = [rng.uniform(-0.3, 0.4), rng.uniform(*opp), rng.uniform(0.0, 0.3), rng.uniform(0.0, 0.3)]
        return np.clip(q, self.lo, self.hi)

    def initial_state(self, rng: np.random.Generator) -> HandState:
        """Palm facing a random surface point from a stand-off, random roll about its normal."""
        i = rng.integers(len(self.obj.samples))
        point, normal = self.obj.samples[i], self.obj.sample_normals[i]
        roll = rng.uniform(0.0, 2.0 * np.pi)
        tangent = frame_from_z_x(normal, rng.normal(size=3))[:, 0]
        tangent = axis_rotation(normal, roll) @ tangent
        # rest frame (finger_dir, n x finger, palm_normal) -> world (tangent, ., -normal)
        rest = np.stack(
            [self.hand.finger_dir, np.cross(self.hand.palm_normal, self.hand.finger_dir), self.hand.palm_normal], axis=1
        )
        world = np.stack([tangent, np.cross(-normal, tangent), -normal], axis=1)
        R = world @ rest.T
        standoff = 0.03
        J0 = self.hand.rest_joints[0]
        trans = point + normal * standoff - J0 - R @ (self.hand.palm_point - J0)
        for _ in range(10):  # a pre-shape whose fingers do not already collide with each other
            q = self.preshape(rng)
            self.hand.set_part_transforms(self.hand.forward(R, trans, q))
            if not any(self._hits_hand(j) for j in range(16)):
                break
        return HandState(R, trans, q)

    # ---- approach and close ---------------------------------------------------------------
    def approach(self, state: HandState) -> tuple[np.ndarray | None, str]:
        """Translation at first contact moving along the palm normal, or None and why not; the hand's
        FCL parts are left at that translation.

        Conservative advancement: a step of the current hand-object distance cannot collide; when
        that distance is small the step is at least ``MIN_APPROACH_STEP_M`` and a collision is bisected
        back to the contact threshold (parts are thicker than the step: no tunnelling).
        """
        a = state.R @ self.hand.palm_normal
        trans = state.trans.copy()
        frames = self.hand.frames(state.R, state.q)  # only the translation changes from here
        T = self.hand.translate(frames, trans)
        self.hand.set_part_transforms(T)
        if any(self._hits_hand(j) for j in range(16)):
            return None, "pre-shape self-collision"
        for _ in range(10):  # back off until the pre-shaped hand is clear of the object
            if not self._hits_object_any():
                break
            trans -= a * 0.02
            T = self.hand.translate(frames, trans)
            self.hand.set_part_transforms(T)
        else:
            return None, "cannot start clear of the object"
        travel_max = 4.0 * self.obj.max_radius + 0.2
        travel = 0.0
        known = np.full(16, -np.inf)  # lower bounds on the parts' distances (see _hand_min_distance)
        for _ in range(400):
            d = self._hand_min_distance(T, known, 0.5 * self.contact_m)
            if d <= 0.5 * self.contact_m:
                return trans, ""
            step = max(d - 0.25 * self.contact_m, MIN_APPROACH_STEP_M)
            if travel + step > travel_max:
                return None, "approach missed the object"
            moved = trans + a * step
            T = self.hand.translate(frames, moved)
            self.hand.set_part_transforms(T)
            if step > d and self._hits_object_any():
                lo, hi = 0.0, step
                while hi - lo > 0.5 * self.contact_m:
                    mid = 0.5 * (lo + hi)
                    self.hand.set_part_transforms(self.hand.translate(frames, trans + a * mid))
                    if self._hits_object_any():
                        hi = mid
                    else:
                        lo = mid
                trans = trans + a * lo
                self.hand.set_part_transforms(self.hand.translate(frames, trans))
                return trans, ""
            trans, travel = moved, travel + step
            known -= step + TRAVEL_SLACK_M
        return None, "approach did not converge"

    def _hits_object_any(self) -> bool:
        return any(self._hits_object(j) for j in range(16))

    def close(self, R: np.ndarray, trans: np.ndarray, q: np.ndarray, depth: float | None = None) -> np.ndarray:
        """Flex each chain until its links touch (see the module docstring); returns the final DOF.
        With ``depth`` (m) a link stops when its vertices are that deep inside the object instead
        (the squeeze). The hand's FCL parts must be set to (R, trans, q) on entry; they are left at
        the result."""
        q = q.copy()
        hand, objs = self.hand, self.hand.fcl_objects
        for c in CLOSE_ORDER:
            joints = CHAIN_JOINTS[c]
            active = 1
            T = None  # the chain's transforms at the last place()

            # place and first_hit are called within this iteration only (B023: they read this chain's names).
            def place(qq, moving):
                nonlocal T
                T = hand.chain_forward(c, R, trans, qq)  # noqa: B023
                for k in range(3 - len(moving), 3):  # moving: the chain's last links
                    objs[joints[k]].setTransform(fcl.Transform(T[k, :3, :3], T[k, :3, 3]))  # noqa: B023

            def first_hit(moving):
                for j in moving:
                    if (self._hits_object(j) if depth is None else self._deeper_than(j, T[joints.index(j)], depth)) \
                            or self._hits_hand(j):  # noqa: B023
                        return j
                return None

            while active <= 3:
                moving = joints[active - 1:]
                dq, bisections = self._closing[c][active]
                q_new = np.clip(q + dq, self.lo, self.hi)
                if np.all(np.abs(q_new - q) <= 1e-8 + 1e-5 * np.abs(q)):  # np.allclose's test, at a tenth of its cost
                    break
                place(q_new, moving)
                hit = first_hit(moving)
                if hit is None:
                    q = q_new
                    continue
                lo, hi = 0.0, 1.0
                for _ in range(bisections):
                    mid = 0.5 * (lo + hi)
                    place(q + mid * (q_new - q), moving)
                    h = first_hit(moving)
                    if h is None:
                        lo = mid
                    else:
                        hi, hit = mid, h
                q = q + lo * (q_new - q)
                place(q, moving)
                active = joints.index(hit) + 2
        return q

    def _deeper_than(self, j: int, T: np.ndarray, depth: float) -> bool:
        """Whether a vertex of part ``j`` (rigidly posed by ``T``) is more than ``depth`` inside the object."""
        if not self._hits_object(j):
            return False
        verts = self.hand.rest_verts[self.hand.part_vertex_ids[j]] @ T[:3, :3].T + T[:3, 3]
        return bool(self.obj.signed_distance(verts).min() < -depth)

    # ---- evaluation ------------------------------------------------------------------------
    def evaluate(self, state: HandState, candidate: int = -1, step: int = -1) -> Grasp:
        trans, why = self.approach(state)
        if trans is None:
            return Grasp(state.R, state.trans, state.q, [], 0.0, 0.0, 0, False, 0.0, 0.0, 0.0, False, why,
                         candidate, step)
        q = self.close(state.R, trans, state.q)  # approach left the FCL parts at (R, trans, q)
        return self.score(state.R, trans, q, candidate, step)

    def squeeze(self, g: Grasp, depth_m: float | None = None) -> Grasp:
        """``g`` closed further until each closing link presses ``depth_m`` (default
        :attr:`squeeze_depth_m`) into the object, or meets a joint limit or another finger; re-scored."""
        self.hand.set_part_transforms(self.hand.forward(g.R, g.trans, g.q))
        q = self.close(g.R, g.trans, g.q, depth=self.squeeze_depth_m if depth_m is None else depth_m)
        s = self.score(g.R, g.trans, q, g.candidate, g.step)
        s.squeezed = True
        s.alternative = g.alternative
        return s

    @property
    def squeeze_depth_m(self) -> float:
        """The squeeze's target depth: ``squeeze_mm``, at most SQUEEZE_BOUND_SHARE of the penetration bound."""
        return min(self.p.squeeze_mm, SQUEEZE_BOUND_SHARE * self.p.max_penetration_mm) * 1e-3

    def score(self, R: np.ndarray, trans: np.ndarray, q: np.ndarray, candidate: int = -1, step: int = -1) -> Grasp:
        """Contacts, quality and rejection of the hand at (R, trans, q)."""
        T = self.hand.forward(R, trans, q)
        self.hand.set_part_transforms(T)
        contacts = find_contacts(self.hand, self.obj, T, self.contact_m, self.p.merge_mm * 1e-3)
        parts = sorted({c.part for c in contacts})
        palm = 0 in parts
        wq = grasp_wrench_quality(np.array([c.point for c in contacts]).reshape(-1, 3),
                                  np.array([c.normal for c in contacts]).reshape(-1, 3),
                                  self.obj.com, self.obj.max_radius, self.p.mu)
        eps, vol = wq.epsilon, wq.volume
        G = grasp_score(eps, vol, len(parts), palm, self.p.palm_gamma)
        pen = self.penetration(T) if eps > 0.0 else math.nan  # not measured where nothing else would reject
        flex = float(self.hand.distal_flexion_deg(q).max())
        reason = ""
        if eps <= 0.0:
            reason = "no force closure"
        elif pen > self.p.max_penetration_mm * 1e-3:
            reason = "penetration"
        elif flex > self.p.max_distal_flex_deg:
            reason = "distal hyper-flexion"
        return Grasp(R, trans, q, contacts, eps, vol, len(parts), palm, G, pen, flex, reason == "", reason,
                     candidate, step, wq.outside)

    def penetration(self, T: np.ndarray) -> float:
        """Deepest skin vertex inside the object, m (approximate signed distance; parts near it only)."""
        centres = np.einsum("jab,jb->ja", T[:, :3, :3], self.hand.part_centres) + T[:, :3, 3]
        near = self.obj.signed_distance(centres) < self.hand.part_radii + 0.002
        ids = np.isin(self.hand.joint_weights.argmax(axis=1), np.flatnonzero(near))
        if not ids.any():
            return 0.0
        verts = self.hand.skin(T)[ids]
        return float(max(0.0, -self.obj.signed_distance(verts).min()))

    @staticmethod
    def energy(g: Grasp) -> float:
        """Annealing energy: -G for valid grasps; for the others, how far the wrench hull misses the
        origin (a slope towards force closure); a small bonus for parts and palm in contact."""
        if not g.contacts:
            return 1.5
        base = -g.G if g.valid else (min(g.outside, 1.0) if g.epsilon <= 0.0 else 0.5)
        return base - 0.02 * g.n_parts - 0.05 * g.palm_contact

    def perturb(self, s: HandState, rng: np.random.Generator) -> HandState:
        """A neighbour: wrist turned about the palm centre and shifted, pre-shape jittered (redrawn
        a few times if its fingers would collide with each other)."""
        dR = random_rotation_small(rng, math.radians(self.p.anneal_rot_deg))
        J0 = self.hand.rest_joints[0]
        pivot = s.R @ (self.hand.palm_point - J0) + J0 + s.trans  # rotate about the palm centre
        R = dR @ s.R
        shift = rng.normal(size=3) * self.p.anneal_shift_mm * 1e-3
        trans = pivot - J0 - R @ (self.hand.palm_point - J0) + shift
        for _ in range(5):
            q = np.clip(s.q + rng.normal(size=20) * math.radians(self.p.anneal_dof_deg), self.lo, self.hi)
            self.hand.set_part_transforms(self.hand.forward(R, trans, q))
            if not any(self._hits_hand(j) for j in range(16)):
                break
        return HandState(R, trans, q)

    def anneal(self, state: HandState, first: Grasp, rng: np.random.Generator, candidate: int, log: list) -> list:
        """The chain's valid grasps (``first`` included if valid), best G first."""
        cur_s, cur_e = state, self.energy(first)
        valid = [first] if first.valid else []
        steps = self.p.anneal_steps
        for k in range(steps):
            temp = self.p.anneal_t0 * (0.02 ** (k / max(1, steps - 1)))
            s = self.perturb(cur_s, rng)
            g = self.evaluate(s, candidate, k)
            log.append(stats_row(g, candidate, k))
            e = self.energy(g)
            if e < cur_e or rng.random() < math.exp(-(e - cur_e) / temp):
                cur_s, cur_e = s, e
            if g.valid:
                valid.append(g)
        return sorted(valid, key=lambda g: (-g.G, g.step))

    def run(self, seed: int, accept=None) -> SearchResult:
        """Search, refine, squeeze and keep the best ``keep`` grasps. ``accept(grasp) -> bool``, when
        given, is a last check of each grasp about to be kept (e.g. a physics simulation; it may record
        figures in ``grasp.checks``): a refused grasp is replaced by the next candidate. The search stops
        once ``keep`` grasps are kept (chains not yet annealed are not); with fewer, another round of
        ``candidates`` new candidates is searched, up to ``rounds`` in all."""
        t0, c0 = time.perf_counter(), time.process_time()
        log: list = []
        kept, squeeze_cpu, accept_cpu, refused = [], 0.0, 0.0, []
        for r in range(self.p.rounds):
            if len(kept) == self.p.keep:
                break
            for g in self._search_round(seed, r, log):  # a generator: break as soon as enough are kept
                if any(k.candidate == g.candidate for k in kept):
                    continue  # an alternative of a chain already kept: kept grasps come from distinct candidates
                chosen = None
                if self.p.squeeze_mm > 0.0:
                    c1 = time.process_time()
                    chosen = self._kept_squeeze(g)
                    squeeze_cpu += time.process_time() - c1
                if chosen is None and g.valid and self.exact_penetration(g) <= self.p.max_penetration_mm * 1e-3:
                    chosen = g  # the touching grasp when no squeeze of it is kept
                if chosen is not None and accept is not None:
                    c1 = time.process_time()
                    passed = accept(chosen)
                    chosen.check_cpu_seconds = time.process_time() - c1
                    accept_cpu += chosen.check_cpu_seconds
                    if not passed:
                        refused.append(chosen)
                        chosen = None
                if chosen is not None:
                    kept.append(chosen)
                    if len(kept) == self.p.keep:
                        break
        kept.sort(key=lambda g: (-g.G, g.candidate))
        return SearchResult(kept, log, time.perf_counter() - t0, time.process_time() - c0, squeeze_cpu, accept_cpu,
                            refused)

    def _search_round(self, seed: int, r: int, log: list):
        """Round ``r``'s grasps to try, best first (a generator: what is not asked for is not searched):
        candidates ``r * candidates`` to ``(r + 1) * candidates - 1`` are evaluated; the ``refine`` best
        (by energy) are annealed one at a time, each chain's best valid grasp yielded once annealed;
        then the best valid grasps of the other chains, best G first."""
        starts = []
        for c in range(r * self.p.candidates, (r + 1) * self.p.candidates):
            rng = np.random.default_rng([int(seed), c])
            s = self.initial_state(rng)
            g = self.evaluate(s, c, -1)
            log.append(stats_row(g, c, -1))
            if g.contacts:
                starts.append((self.energy(g), c, s, g, rng))
        starts.sort(key=lambda t: (t[0], t[1]))
        n_refine = self.p.refine or 2 * self.p.keep
        rest = [g for _, _, _, g, _ in starts[n_refine:] if g.valid]
        for _, c, s, g, rng in starts[:n_refine]:
            chain = self.anneal(s, g, rng, c, log)
            if chain:
                yield chain[0]
                for a in chain[1:1 + ALTERNATIVES]:
                    a.alternative = True
                    rest.append(a)
        yield from sorted(rest, key=lambda g: (-g.G, g.candidate, g.step))

    def _kept_squeeze(self, g: Grasp) -> Grasp | None:
        """The squeeze of ``g`` at the target depth, else at half of it: the first that is valid, within
        the penetration bound (exactly) and with every part of ``g`` still in contact; or None."""
        parts = {c.part for c in g.contacts}
        for depth in (self.squeeze_depth_m, 0.5 * self.squeeze_depth_m):
            s = self.squeeze(g, depth)
            if s.valid and {c.part for c in s.contacts} >= parts \
                    and self.exact_penetration(s) <= self.p.max_penetration_mm * 1e-3:
                return s
        return None

    def exact_penetration(self, g: Grasp) -> float:
        """Deepest skin vertex of ``g`` inside the object, m, exactly (stored in ``g.max_penetration_m``)."""
        verts = self.hand.skin(self.hand.forward(g.R, g.trans, g.q))
        near = verts[self.obj.signed_distance(verts) < 0.002]
        exact = self.obj.signed_distance_exact(near)
        g.max_penetration_m = float(max(0.0, -exact.min())) if len(exact) else 0.0
        return g.max_penetration_m


def stats_row(g: Grasp, candidate: int, step: int) -> dict:
    return {"candidate": candidate, "step": step, "epsilon": g.epsilon, "volume": g.volume, "N_p": g.n_parts,
            "palm_contact": g.palm_contact, "G": g.G,
            "max_penetration_mm": None if math.isnan(g.max_penetration_m) else g.max_penetration_m * 1e3,
            "distal_flex_deg": g.distal_flex_deg, "valid": g.valid, "reason": g.reason}
