"""Skin colour from two chromophores: epidermal melanin and dermal blood (numpy).

A person's skin is three numbers: the melanosome volume fraction of the epidermis (``melanin``), the
blood volume fraction of the dermis (``blood``) and its oxygen saturation (``oxygen``). Their diffuse
reflectance spectrum, 400-700 nm every 10 nm, is a two-layer model: light crosses the epidermis
twice (Beer-Lambert) and the dermis reflects it as a Kubelka-Munk semi-infinite layer, plus a
spectrally flat surface term. The spectrum is integrated with the CIE 1931 observer into linear
sRGB (a perfect reflector maps to (1, 1, 1)).

Sources of the optical constants (cited in comments where used):
- Jacques S. L., "Optical properties of biological tissues: a review", Phys. Med. Biol. 58 (2013)
  R37-R61: melanin absorption 519 (lambda / 500 nm)^-3.5 cm^-1, the bloodless-tissue baseline,
  reduced scattering of skin 46 (lambda / 500 nm)^-1.421 cm^-1; melanosome fractions of
  1.3-6.3 % (light), 11-16 % (moderately pigmented) and 18-43 % (darkly pigmented) epidermis
  (also in Jacques' "Skin optics" note, Oregon Medical Laser Center News, 1998).
- Prahl S., "Tabulated molar extinction coefficient for hemoglobin in water" (OMLC, 1999), at 20 nm
  steps below (values as recalled from that table, not re-checked here: the fit below and
  tests/test_textures_body.py check the resulting colours, not the spectrum); blood 150 g/L of
  haemoglobin (64,500 g/mol).
- Wyman, Sloan and Shirley, "Simple analytic approximations to the CIE XYZ color matching
  functions", JCGT 2(2), 2013 (the multi-lobe fit).
The epidermis thickness (80 um), the Kubelka-Munk K = 4 mu_a, S = 0.75 mu_s' and the 6 % surface
term were fitted here so that the range of the model reproduces measured skin colour: CIELAB of
light to dark skin, L* about 70 to 35, and the individual typology angle (ITA = atan((L* - 50) / b*))
of Chardon, Cretois and Hourseau, "Skin colour typology and suntanning pathways", Int. J. Cosmet.
Sci. 13 (1991) 191-208, from very light (> 55 deg) to dark (< -30 deg), the range Del Bino and
Bernerd, Br. J. Dermatol. 169 Suppl. 3 (2013) 33-40, report over 3,500 people of several origins.
"""

from __future__ import annotations

import numpy as np

WAVELENGTHS = np.arange(400.0, 701.0, 10.0)  # nm

# The drawn ranges. Melanin log-uniform over Jacques' light-to-dark fractions (extended to 50 %);
# dermal blood 0.5-4 %; saturation of dermal blood 60-90 %.
MELANIN_RANGE = (0.01, 0.5)
BLOOD_RANGE = (0.005, 0.04)
OXYGEN_RANGE = (0.6, 0.9)

_EPIDERMIS_CM = 0.008
_K_SCALE, _S_SCALE, _SURFACE = 4.0, 0.75, 0.06

# Prahl (1999), molar extinction coefficients (cm^-1 / M) of oxy- and deoxyhaemoglobin, 400-700 nm by 20 nm.
_HB_NM = np.arange(400.0, 701.0, 20.0)
_HBO2 = np.array([266232, 407560, 62816, 33209, 23684, 20932, 24202, 53236, 32613, 50104, 3200, 942,
                  442, 320, 277, 290], float)
_HB = np.array([223296, 325000, 413300, 103292, 23388, 20035, 31590, 46592, 53412, 37020, 14677, 6509,
                4131, 3227, 2407, 1794], float)

_XYZ_TO_RGB = np.array([[3.2406, -1.5372, -0.4986], [-0.9689, 1.8758, 0.0415], [0.0557, -0.2040, 1.0570]])
_RGB_TO_XYZ = np.array([[0.4124, 0.3576, 0.1805], [0.2126, 0.7152, 0.0722], [0.0193, 0.1192, 0.9505]])


def _lobe(x, mu, s1, s2):
    return np.exp(-0.5 * ((x - mu) / np.where(x < mu, s1, s2)) ** 2)


def _cmf(lam: np.ndarray) -> np.ndarray:
    """(L, 3) CIE 1931 x, y, z colour matching functions (Wyman, Sloan and Shirley 2013)."""
    x = 1.056 * _lobe(lam, 599.8, 37.9, 31.0) + 0.362 * _lobe(lam, 442.0, 16.0, 26.7) \
        - 0.065 * _lobe(lam, 501.1, 20.4, 26.2)
    y = 0.821 * _lobe(lam, 568.8, 46.9, 40.5) + 0.286 * _lobe(lam, 530.9, 16.3, 31.1)
    z = 1.217 * _lobe(lam, 437.0, 11.8, 36.0) + 0.681 * _lobe(lam, 459.0, 26.0, 13.8)
    return np.stack([x, y, z], axis=1)


_SPECTRUM_TO_RGB = (_XYZ_TO_RGB @ _cmf(WAVELENGTHS).T) / (_XYZ_TO_RGB @ _cmf(WAVELENGTHS).sum(0))[:, None]
_MELANIN = 519.0 * (WAVELENGTHS / 500.0) ** -3.5  # cm^-1, Jacques 2013
_BASELINE = 0.0244 + 8.53 * np.exp(-(WAVELENGTHS - 154.0) / 66.2)  # cm^-1, Jacques 1998
_SCATTER = 46.0 * (WAVELENGTHS / 500.0) ** -1.421  # reduced scattering mu_s', cm^-1, Jacques 2013
_BLOOD_OXY = np.log(10) * np.interp(WAVELENGTHS, _HB_NM, _HBO2) * 150.0 / 64500.0  # cm^-1
_BLOOD_DEOXY = np.log(10) * np.interp(WAVELENGTHS, _HB_NM, _HB) * 150.0 / 64500.0


def reflectance(melanin, blood, oxygen) -> np.ndarray:
    """(..., L) diffuse reflectance spectra of skin with the given chromophore fractions (broadcast)."""
    m, b, s = (np.asarray(v, float)[..., None] for v in (melanin, blood, oxygen))
    epidermis = m * _MELANIN + (1.0 - m) * _BASELINE
    transmit = np.exp(-epidermis * _EPIDERMIS_CM)
    k = _K_SCALE * (b * (s * _BLOOD_OXY + (1.0 - s) * _BLOOD_DEOXY) + (1.0 - b) * _BASELINE)
    ks = k / (_S_SCALE * _SCATTER)
    dermis = 1.0 + ks - np.sqrt(ks * ks + 2.0 * ks)  # Kubelka-Munk, semi-infinite layer
    return _SURFACE + (1.0 - _SURFACE) * transmit ** 2 * dermis


def skin_albedo(melanin, blood, oxygen) -> np.ndarray:
    """(..., 3) linear sRGB albedo of skin with the given chromophore fractions (broadcast)."""
    return np.clip(reflectance(melanin, blood, oxygen) @ _SPECTRUM_TO_RGB.T, 0.0, 1.0)


def sample_skin(rng: np.random.Generator) -> dict:
    """A person's chromophores: {"melanin", "blood", "oxygen"} volume fractions."""
    lo, hi = np.log(MELANIN_RANGE)
    return {"melanin": float(np.exp(rng.uniform(lo, hi))), "blood": float(rng.uniform(*BLOOD_RANGE)),
            "oxygen": float(rng.uniform(*OXYGEN_RANGE))}


def skin_from_tone(tone) -> dict:
    """The chromophores whose albedo is nearest a linear RGB skin tone (for specs that stored only a tone)."""
    m = np.exp(np.linspace(*np.log(MELANIN_RANGE), 64))[:, None]
    b = np.linspace(*BLOOD_RANGE, 16)[None, :]
    rgb = skin_albedo(m, b, 0.75)
    i, j = np.unravel_index(np.argmin(((rgb - np.asarray(tone, float)) ** 2).sum(-1)), rgb.shape[:2])
    return {"melanin": float(m[i, 0]), "blood": float(b[0, j]), "oxygen": 0.75}


def lab(rgb: np.ndarray) -> np.ndarray:
    """(..., 3) linear sRGB -> CIELAB (D65)."""
    xyz = np.asarray(rgb, float) @ _RGB_TO_XYZ.T / _RGB_TO_XYZ.sum(1)
    f = np.where(xyz > 0.008856, np.cbrt(xyz), 7.787 * xyz + 16.0 / 116.0)
    return np.stack([116.0 * f[..., 1] - 16.0, 500.0 * (f[..., 0] - f[..., 1]), 200.0 * (f[..., 1] - f[..., 2])], -1)


def ita(rgb: np.ndarray) -> np.ndarray:
    """Individual typology angle (degrees) of linear sRGB skin colours: atan((L* - 50) / b*)."""
    c = lab(rgb)
    return np.degrees(np.arctan2(c[..., 0] - 50.0, c[..., 2]))


class AlbedoTable:
    """Skin albedo over multipliers of a person's melanin and blood, tabulated once per person and
    interpolated (bilinear) per texel in the logs of the multipliers (the spectral model per texel
    would cost 31 wavelengths each)."""

    LOG_RANGE = (-2.5, 1.0)  # natural log of the multipliers tabulated

    def __init__(self, skin: dict, steps: int = 24):
        self.steps = steps
        lo, hi = self.LOG_RANGE
        k = np.exp(np.linspace(lo, hi, steps))
        m = np.clip(skin["melanin"] * k, 0.0, 0.9)[:, None]
        b = np.clip(skin["blood"] * k, 0.0, 0.5)[None, :]
        self.table = skin_albedo(m, b, skin["oxygen"])  # (steps, steps, 3)
        self._planar = np.ascontiguousarray(self.table.reshape(-1, 3).T, dtype=np.float32)  # (3, steps * steps)

    def __call__(self, log_melanin_gain: np.ndarray, log_blood_gain: np.ndarray) -> np.ndarray:
        """(3, N) float32 albedo (channels first) at (N,) natural logs of the melanin and blood multipliers."""
        lo, hi = self.LOG_RANGE
        top = self.steps - 1
        scale = np.float32(top / (hi - lo))
        x = np.clip((np.asarray(log_melanin_gain, np.float32) - np.float32(lo)) * scale, 0, top)
        y = np.clip((np.asarray(log_blood_gain, np.float32) - np.float32(lo)) * scale, 0, top)
        i, j = np.minimum(x.astype(np.intp), top - 1), np.minimum(y.astype(np.intp), top - 1)
        fx, fy = x - i.astype(np.float32), y - j.astype(np.float32)
        k, s = i * self.steps + j, self.steps
        out = np.empty((3, len(k)), np.float32)
        for c, t in enumerate(self._planar):
            out[c] = ((np.take(t, k) * (1 - fx) + np.take(t, k + s) * fx) * (1 - fy)
                      + (np.take(t, k + 1) * (1 - fx) + np.take(t, k + s + 1) * fx) * fy)
        return out
