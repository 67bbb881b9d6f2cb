"""Joint limits of the rigid-part hand, one row per degree of freedom, with their source.

The hand has 20 DOF, 4 per chain in MANO chain order (index, middle, pinky, ring, thumb):
abduction and flexion at the proximal joint, then flexion of the middle and distal joints. Angles are
about axes derived from the hand's own rest geometry (see :mod:`grasping.hand`): flexion moves a
bone towards the palm normal, abduction rotates the proximal joint about the palm normal.

Sources. Fingers: the static constraints of Lin, Wu & Huang, "Modeling the constraints of human
hand motion", IEEE Workshop on Human Motion 2000 (MCP flexion 0..90, PIP 0..110, DIP 0..90, MCP
abduction -15..15 deg; DIP = 2/3 PIP in free motion), which match the active ranges of Hume et al.,
"Functional range of motion of the joints of the hand", J. Hand Surg. 1990 (rounded). We allow 10 deg
of MCP hyperextension and 20 deg of abduction for pre-shapes. Thumb: this project's choice for a
two-axis carpometacarpal joint (abduction across and opposition towards the palm) plus MCP and IP
flexion, inside the ranges of Cobos et al., "Efficient human hand kinematics for manipulation
tasks", IROS 2008 (Table I); not a measurement. ObMan's filter on distal flexion (94 deg) is applied
separately, in the search.
"""

from __future__ import annotations

import numpy as np

CHAINS = ("index", "middle", "pinky", "ring", "thumb")
DOF_KINDS = ("abduction", "flex_proximal", "flex_middle", "flex_distal")

# (chain kind, dof kind): (low_deg, high_deg)
LIMITS_DEG = {
    ("finger", "abduction"): (-20.0, 20.0),
    ("finger", "flex_proximal"): (-10.0, 90.0),
    ("finger", "flex_middle"): (0.0, 110.0),
    ("finger", "flex_distal"): (0.0, 90.0),
    ("thumb", "abduction"): (-30.0, 30.0),
    ("thumb", "flex_proximal"): (-15.0, 70.0),
    ("thumb", "flex_middle"): (-10.0, 70.0),
    ("thumb", "flex_distal"): (-15.0, 85.0),
}

# Closing speed of each flexion DOF relative to the proximal one: GraspIt's autoGrasp moves all DOF
# at their velocities; 2/3 for the distal joint is Lin et al.'s DIP/PIP coupling.
CLOSE_SPEED = {"flex_proximal": 1.0, "flex_middle": 1.0, "flex_distal": 2.0 / 3.0}


def dof_names() -> list[str]:
    return [f"{c}_{k}" for c in CHAINS for k in DOF_KINDS]


def limits_table() -> np.ndarray:
    """(20, 2) lower/upper limit of each DOF in radians, in :func:`dof_names` order."""
    rows = []
    for c in CHAINS:
        kind = "thumb" if c == "thumb" else "finger"
        rows += [LIMITS_DEG[(kind, k)] for k in DOF_KINDS]
    return np.radians(np.array(rows, dtype=float))
