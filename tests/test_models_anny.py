"""The Anny rig export and our numpy forward pass against Anny's own (torch) forward pass."""

import os
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

from obman_gen.models import rig_cache
from obman_gen.models.hand import load_hand

ROOT = Path(__file__).resolve().parents[1]


def test_export_runs_in_a_subprocess_and_the_cache_is_reused(tmp_path, monkeypatch):
    monkeypatch.setenv("OBMAN_GEN_CACHE", str(tmp_path))
    path = rig_cache.rig_path("hand_right")
    assert path.parent.parent == tmp_path / "rigs"
    assert rig_cache.anny_version() in path.parent.name
    assert not path.exists()
    rig_cache.ensure_rigs("hand_right")
    assert path.exists()
    with np.load(path) as rig:
        assert rig["template"].shape == (1609, 3) and rig["faces"].shape == (3196, 3)
        assert str(rig["anny_version"]) == rig_cache.anny_version()
    stamp = path.stat().st_mtime_ns

    def no_export(*args, **kwargs):
        raise AssertionError("the cached rig should have been reused")

    monkeypatch.setattr(rig_cache, "run_export", no_export)
    assert rig_cache.ensure_rigs("hand_right")["hand_right"] == path
    assert load_hand("anny", "right").num_verts == 1609
    assert path.stat().st_mtime_ns == stamp
    # Loading a cached rig never imports torch (checked in a fresh process: other tests may import it here).
    code = ("import sys; from obman_gen.models.hand import load_hand; load_hand('anny', 'right'); "
            "assert 'torch' not in sys.modules; print('ok')")
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT,
                         env={**os.environ, "OBMAN_GEN_CACHE": str(tmp_path)})
    assert res.stdout.strip() == "ok", res.stderr[-1000:]


# Runs in a subprocess (imports torch): Anny's forward pass for the poses in "poses.npz", with each
# of our joint rotations turned into Anny's 'local-ref' deltas as Anny's forward_kinematic documents
# them: for bone c of parent p, rest rotation R_c and reference orientation U_c, A_c = U_c R_c^T,
# D_c = A_p L_c A_c^T, d_c = 0, where L_c is our local rotation of the bone (the global one for the
# root, identity for the wrist and metacarpals); for the root D_0 = U_0 L_0 R_0 U_0^T, d_0 = U_0 (h_0 + t).
ANNY_SCRIPT = textwrap.dedent(
    """
    import sys, numpy as np, torch
    from scipy.spatial.transform import Rotation
    from obman_gen.models.anny_export import build_anny_model, SHAPE_PHENOTYPES
    from obman_gen.models.hand import ANNY_BONE_TO_MANO
    data = np.load(sys.argv[1])
    model = build_anny_model(sys.argv[2])
    names = [label.rsplit(".", 1)[0] for label in model.bone_labels]
    parents = model.bone_parents
    with torch.no_grad():
        rest = model()
    R = rest["rest_bone_poses"][0, :, :3, :3].numpy()
    h0 = rest["rest_bone_heads"][0, 0].numpy()
    U = model.reference_bone_orientations.numpy()
    A = U @ R.transpose(0, 2, 1)
    first = {}
    for b, n in enumerate(names):
        first.setdefault(ANNY_BONE_TO_MANO[n], b)
    first[0] = names.index("root")
    verts = []
    for pose, trans in zip(data["poses"], data["trans"]):
        rot = Rotation.from_rotvec(pose.reshape(16, 3)).as_matrix()
        D = np.tile(np.eye(4), (len(names), 1, 1))
        for joint, b in first.items():
            L = rot[joint]
            if b == 0:
                D[0, :3, :3] = U[0] @ L @ R[0] @ U[0].T
                D[0, :3, 3] = U[0] @ (h0 + trans)
            else:
                D[b, :3, :3] = A[parents[b]] @ L @ A[b].T
        for b in range(1, len(names)):
            if b not in first.values():
                D[b, :3, :3] = A[parents[b]] @ A[b].T
        with torch.no_grad():
            out = model(pose_parameters=torch.from_numpy(D)[None], pose_parameterization="local-ref")
        verts.append(out["vertices"][0].numpy() - h0)
    phen = {k: float(v) for k, v in zip(SHAPE_PHENOTYPES, data["phenotypes"])}
    with torch.no_grad():
        shaped = model(phenotype_kwargs=phen)
    rest_shaped = shaped["rest_vertices"][0].numpy() - shaped["rest_bone_heads"][0, 0].numpy()
    np.savez(sys.argv[3], verts=np.array(verts), rest_shaped=rest_shaped)
    """
)


@pytest.mark.parametrize("side", ["right", "left"])
def test_numpy_forward_matches_anny(side, tmp_path):
    hand = load_hand("anny", side)
    rng = np.random.default_rng(7)
    poses = rng.normal(0.0, 0.6, (3, 48))
    trans = rng.normal(0.0, 0.2, (3, 3))
    # One phenotype in which Anny is exactly linear (gender; several at once have cross terms).
    shape = np.array([0.6, 0, 0, 0, 0, 0, 0, 0, 0, 0])
    phenotypes = 0.5 + 0.5 * shape[:6]
    np.savez(tmp_path / "poses.npz", poses=poses, trans=trans, phenotypes=phenotypes)
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    subprocess.run(
        [sys.executable, "-c", ANNY_SCRIPT, str(tmp_path / "poses.npz"), f"hand_{side}", str(tmp_path / "anny.npz")],
        env=env, check=True, capture_output=True,
    )  # fmt: skip
    anny = np.load(tmp_path / "anny.npz")
    for pose, t, expected in zip(poses, trans, anny["verts"]):
        ours = hand.forward(pose, trans=t).verts
        assert np.abs(ours - expected).max() < 1e-5
        assert np.abs(ours - hand.template).max() > 0.02  # the poses are not trivial
    assert np.abs(hand.mesh.shaped(shape)[0] - anny["rest_shaped"]).max() < 1e-5
