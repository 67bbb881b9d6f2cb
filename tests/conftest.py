"""Fixtures shared by the grasp-search tests: the synthetic box hand and a capsule to grasp."""

import pytest
import trimesh

from grasping import RigidHand
from grasping.synthetic import box_hand


@pytest.fixture(scope="module")
def hand():
    return RigidHand.from_skinning(**box_hand())


@pytest.fixture(scope="module")
def capsule():
    return trimesh.creation.capsule(height=0.12, radius=0.02)
