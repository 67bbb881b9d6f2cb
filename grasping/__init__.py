"""Grasp synthesis for a skinned hand and a closed object mesh (numpy, scipy, trimesh, python-fcl).

Standalone: knows nothing of obman_gen or Blender. See :mod:`grasping.search` for the method.
"""

from .contacts import Contact, find_contacts
from .hand import CHAIN_JOINTS, MANO_PARENTS, PART_NAMES, RigidHand
from .objects import GraspObject
from .quality import WrenchQuality, contact_wrenches, grasp_score, grasp_wrench_quality, hull_quality
from .search import Grasp, GraspSearch, SearchParams, SearchResult

__all__ = ["Contact", "find_contacts", "CHAIN_JOINTS", "MANO_PARENTS", "PART_NAMES", "RigidHand", "GraspObject",
           "WrenchQuality", "contact_wrenches", "grasp_score", "grasp_wrench_quality", "hull_quality", "Grasp",
           "GraspSearch", "SearchParams", "SearchResult"]
