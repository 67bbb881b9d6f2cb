"""The closing squeeze: kept grasps press their fingers into the object, within the penetration bound."""

import numpy as np
import pytest
import trimesh

from grasping import CHAIN_JOINTS, GraspObject, GraspSearch, SearchParams
from grasping.search import HandState

SEARCH = dict(keep=2, candidates=10, anneal_steps=3, refine=1)


@pytest.fixture(scope="module")
def touching(hand, capsule):
    return GraspSearch(hand, GraspObject(capsule), SearchParams(**SEARCH, squeeze_mm=0.0)).run(seed=7)


@pytest.fixture(scope="module")
def squeezed(hand, capsule):
    return GraspSearch(hand, GraspObject(capsule), SearchParams(**SEARCH, squeeze_mm=1.0)).run(seed=7)


def part_depths(hand, mesh, g) -> np.ndarray:
    """(16,) deepest skin vertex of each part inside ``mesh``, m (negative: outside), by trimesh."""
    depth = trimesh.proximity.signed_distance(mesh, hand.skin(hand.forward(g.R, g.trans, g.q)))  # + inside
    owner = hand.joint_weights.argmax(axis=1)
    return np.array([depth[owner == j].max() for j in range(16)])


def test_squeeze_leaves_the_search_alone_and_keeps_the_same_candidates(touching, squeezed):
    assert squeezed.evaluated == touching.evaluated
    assert sorted(g.candidate for g in squeezed.grasps) == sorted(g.candidate for g in touching.grasps)
    assert squeezed.squeeze_cpu_seconds > 0.0 and touching.squeeze_cpu_seconds == 0.0


def test_squeezed_grasps_press_in_within_the_bound_and_lose_no_contact(hand, capsule, touching, squeezed):
    before = {g.candidate: g for g in touching.grasps}
    assert all(g.squeezed and g.valid and g.epsilon > 0 for g in squeezed.grasps)
    for g in squeezed.grasps:
        old = before[g.candidate]
        assert g.n_parts >= old.n_parts
        depth, old_depth = part_depths(hand, capsule, g), part_depths(hand, capsule, old)
        assert old_depth.max() < 0.2e-3 < 0.7e-3 < depth.max() <= 1.5e-3
        assert g.max_penetration_m == pytest.approx(max(0.0, depth.max()), abs=1e-6)
    assert [g.G for g in squeezed.grasps] == sorted((g.G for g in squeezed.grasps), reverse=True)


def test_each_touching_finger_presses_deeper_on_a_cylinder(hand):
    """A hand-built grasp: the box hand below a cylinder lying across its fingers, approached along
    the palm normal and closed; the squeeze presses every touching chain in by at least 0.5 mm."""
    cylinder = trimesh.creation.cylinder(radius=0.02, height=0.10,
                                         transform=trimesh.transformations.rotation_matrix(np.pi / 2, [0, 1, 0]))
    cylinder.apply_translation([0.0, 0.105, 0.035])
    search = GraspSearch(hand, GraspObject(cylinder), SearchParams(squeeze_mm=1.0))
    g = search.evaluate(HandState(np.eye(3), np.array([0.0, 0.0, -0.03]), np.zeros(20)))
    s = search.squeeze(g)
    before, after = part_depths(hand, cylinder, g), part_depths(hand, cylinder, s)
    touching_chains = [c for c, chain in enumerate(CHAIN_JOINTS) if before[list(chain)].max() > -0.5e-3]
    assert len(touching_chains) == 5
    for c in touching_chains:
        chain = list(CHAIN_JOINTS[c])
        assert after[chain].max() > before[chain].max() + 0.5e-3
    assert after.max() <= 1.3e-3
    assert {c.part for c in s.contacts} >= {c.part for c in g.contacts}
    assert np.all(s.q >= g.q - 1e-12)  # closing only flexes


def test_squeeze_depth_stays_below_a_tight_penetration_bound(hand, capsule):
    params = SearchParams(**SEARCH, squeeze_mm=1.5, max_penetration_mm=0.8)
    res = GraspSearch(hand, GraspObject(capsule), params).run(seed=7)
    assert res.grasps and any(g.squeezed for g in res.grasps)
    for g in res.grasps:
        assert part_depths(hand, capsule, g).max() <= 0.8e-3
