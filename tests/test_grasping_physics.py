"""The physics check's object collision shape: V-HACD hulls fitted to the surface they approximate."""

import numpy as np
import trimesh

from obman_gen.dataset import stats as S


def test_fitted_hulls_stand_on_the_surface_not_a_voxel_outside(tmp_path):
    sphere = trimesh.creation.icosphere(subdivisions=4, radius=0.05)
    src, out = tmp_path / "in.obj", tmp_path / "out.obj"
    src.write_text(sphere.export(file_type="obj"))
    with S._silenced():
        S._pybullet().vhacd(str(src), str(out), str(tmp_path / "log.txt"), resolution=S.VHACD_RESOLUTION)
    raw = trimesh.load(out, force="mesh", process=False)
    fitted_path = tmp_path / "fitted.obj"
    fitted_path.write_text(S.fitted_hulls(out.read_text(), sphere))
    fitted = trimesh.load(fitted_path, force="mesh", process=False)
    assert np.linalg.norm(raw.vertices, axis=1).max() > 0.05 + 5e-4  # V-HACD's voxel hulls stand outside
    assert np.linalg.norm(fitted.vertices, axis=1).max() <= 0.05 + 1e-6
    assert fitted.is_watertight and fitted.volume > 0.99 * sphere.volume  # and not inscribed between few vertices
