"""Grasp search on a synthetic box hand and a capsule: contacts, penetration, determinism."""

import math

import fcl
import numpy as np
import pytest
import trimesh
from helpers.box_hand import box_hand

from grasping import GraspObject, GraspSearch, RigidHand, SearchParams
from grasping.io import grasp_record

PARAMS = SearchParams(keep=2, candidates=10, anneal_steps=3, refine=1)


@pytest.fixture(scope="module")
def result(hand, capsule):
    return GraspSearch(hand, GraspObject(capsule), PARAMS).run(seed=7)


def test_finds_force_closure_grasps_sorted_by_score(result):
    assert len(result.grasps) == 2
    assert all(g.epsilon > 0 and g.valid for g in result.grasps)
    assert result.grasps[0].G >= result.grasps[1].G
    assert len(result.evaluated) == PARAMS.candidates + PARAMS.refine * PARAMS.anneal_steps


def test_score_follows_obman_formula(result):
    for g in result.grasps:
        parts = {c.part for c in g.contacts}
        assert g.n_parts == len(parts) and g.palm_contact == (0 in parts)
        gamma = 3.0 if g.palm_contact else 1.0
        assert g.G == pytest.approx(gamma * math.sqrt(len(parts)) * math.hypot(g.epsilon, g.volume))


def test_kept_grasps_do_not_penetrate_and_contacts_lie_on_the_surface(hand, capsule, result):
    for g in result.grasps:
        verts = hand.skin(hand.forward(g.R, g.trans, g.q))
        depth = trimesh.proximity.signed_distance(capsule, verts)  # trimesh: positive inside
        assert depth.max() <= 2e-3
        assert g.max_penetration_m == pytest.approx(max(0.0, depth.max()), abs=1e-6)
        pts = np.array([c.point for c in g.contacts])
        normals = np.array([c.normal for c in g.contacts])
        _, dist, _ = trimesh.proximity.closest_point(capsule, pts)
        assert dist.max() < 5e-4
        assert capsule.contains(pts + 2e-3 * normals).all()       # inward normals
        assert not capsule.contains(pts - 2e-3 * normals).any()


def test_approach_stops_within_the_contact_threshold(hand, capsule):
    search = GraspSearch(hand, GraspObject(capsule), PARAMS)
    stops = 0
    for c in range(6):
        state = search.initial_state(np.random.default_rng([1, c]))
        trans, _ = search.approach(state)
        if trans is None:
            continue
        stops += 1
        hand.set_part_transforms(hand.forward(state.R, trans, state.q))
        obj = search.obj.fcl_object
        d = min(fcl.distance(o, obj, fcl.DistanceRequest(), fcl.DistanceResult()) for o in hand.fcl_objects)
        assert 0.0 < d <= PARAMS.contact_mm * 1e-3
    assert stops >= 3


def test_same_seed_same_grasps(hand, capsule, result):
    again = GraspSearch(hand, GraspObject(capsule), PARAMS).run(seed=7)
    first = [grasp_record(g, hand, "right", 7) for g in result.grasps]
    assert [grasp_record(g, hand, "right", 7) for g in again.grasps] == first
    other = GraspSearch(hand, GraspObject(capsule), PARAMS).run(seed=8)
    assert [grasp_record(g, hand, "right", 8)["mano_pose"] for g in other.grasps] != [r["mano_pose"] for r in first]


def test_rejects_open_meshes():
    box = trimesh.creation.box((0.05, 0.05, 0.05))
    box.update_faces(np.arange(len(box.faces)) > 0)
    with pytest.raises(ValueError, match="watertight"):
        GraspObject(box)


def test_left_hand_grasps_too(capsule):
    left = RigidHand.from_skinning(**box_hand("left"))
    res = GraspSearch(left, GraspObject(capsule), PARAMS).run(seed=7)
    assert res.grasps and all(g.epsilon > 0 for g in res.grasps)


def test_search_stops_once_enough_grasps_are_kept_and_searches_again_when_short(hand, capsule):
    """No chain is annealed after the one that gave the grasp asked for; when the accept check refuses
    every grasp, each of the rounds evaluates new candidates (and nothing is kept)."""
    obj = GraspObject(capsule)
    params = SearchParams(keep=1, candidates=6, anneal_steps=2, refine=3, rounds=2)
    early = 0
    for seed in range(4):
        once = GraspSearch(hand, obj, params).run(seed=seed)
        annealed = list(dict.fromkeys(r["candidate"] for r in once.evaluated if r["step"] >= 0))
        assert len(once.grasps) == 1 and len(once.evaluated) == params.candidates + len(annealed) * params.anneal_steps
        if once.grasps[0].candidate in annealed:
            assert annealed[-1] == once.grasps[0].candidate
        else:
            assert len(annealed) == params.refine
        early += len(annealed) < params.refine
    assert early > 0
    tried = []
    none = GraspSearch(hand, obj, params).run(seed=3, accept=lambda g: tried.append(g.candidate) or False)
    assert none.grasps == [] and len(none.refused) == len(tried) > 0
    rows = none.evaluated
    assert len(rows) == params.rounds * (params.candidates + params.refine * params.anneal_steps)
    assert sorted({r["candidate"] for r in rows if r["step"] == -1}) == list(range(params.rounds * params.candidates))


def test_a_refused_chain_offers_its_next_best_grasps_and_kept_ones_are_distinct_candidates(hand, capsule):
    """When the accept check refuses an annealed chain's best grasp, the chain's next-best valid grasps
    (other annealing steps, lower G) are tried later; two kept grasps never come from one candidate."""
    obj = GraspObject(capsule)
    params = SearchParams(keep=2, candidates=6, anneal_steps=8, refine=2, rounds=1)
    alternatives = 0
    for seed in range(3):
        tried = []

        def accept(g, tried=tried):  # refuse the first grasp offered of each candidate
            tried.append((g.candidate, g.step, g.G))
            return sum(c == g.candidate for c, _, _ in tried) > 1

        result = GraspSearch(hand, obj, params).run(seed=seed, accept=accept)
        kept = [g.candidate for g in result.grasps]
        assert len(kept) == len(set(kept))
        for c in kept:  # nothing of a candidate is offered once one of its grasps is kept
            offers = [t for t in tried if t[0] == c]
            assert offers[-1][1] in [g.step for g in result.grasps if g.candidate == c]
        for c in {t[0] for t in tried}:
            offers = [(s, G) for cc, s, G in tried if cc == c]
            alternatives += len(offers) > 1
            assert len({s for s, _ in offers}) == len(offers)  # each offer is another annealing step
    assert alternatives > 0
