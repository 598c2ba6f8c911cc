#!/usr/bin/env python3
"""The plain 1 nm point sum of the default soap LUT's grid in numpy, for `thinfilm-bake bake-times
--numpy` to time beside the bake: Eq. 5 at every wavelength of bake/data's CIE 1931 observer under
D65, s and p, at every texel, converted to linear Rec.709 with RGB (1, 1, 1) at the illuminant's
white, as `bake::bake_point_sum` does (test `bake::tests::the_numpy_point_sum_is_the_point_sum`), written as fast as numpy
allows for this film. No bin average (Eq. 8): for timing only.

Usage: point_sum.py WIDTH HEIGHT [--texels]. Prints the seconds the sum took (the tables' loading
not counted), and with --texels every texel's six channels after it, a line each, row by row.
"""
import pathlib
import sys
import time

import numpy as np

DATA = pathlib.Path(__file__).resolve().parent.parent / "data"
# The soap film of `LutSpec::soap_default`: air | n = 1.33 | air, films 0-2000 nm, cos 0-1, both
# axes sqrt (sample i of n at u = i / (n - 1), x proportional to u^2).
ETA_FILM = 1.33
THICKNESS_MAX_NM = 2000.0
REC709_XY = [(0.64, 0.33), (0.30, 0.60), (0.15, 0.06)]


def table(name):
    rows = []
    for line in open(DATA / name):
        if line.startswith("#") or not line.strip():
            continue
        try:
            rows.append([float(x) for x in line.split(",")])
        except ValueError:  # the header
            pass
    return np.array(rows)


def rgb_weights():
    """Per wavelength, the RGB weight of a reflectance sample (Y of a perfect reflector 1)."""
    cmf, d65 = table("cie_1931_2deg_xyz_1nm.csv"), table("cie_d65_1nm.csv")
    lambda_nm = cmf[:, 0]
    xyz = cmf[:, 1:] * np.interp(lambda_nm, d65[:, 0], d65[:, 1])[:, None]
    xyz /= xyz[:, 1].sum()
    white = xyz.sum(axis=0)
    primaries = np.array([[x / y, 1.0, (1.0 - x - y) / y] for x, y in REC709_XY]).T
    rgb_to_xyz = primaries * np.linalg.solve(primaries, white)
    return lambda_nm, xyz @ np.linalg.inv(rgb_to_xyz).T


def point_sum(width, height, lambda_nm, weights):
    d_nm = THICKNESS_MAX_NM * (np.arange(width) / (width - 1)) ** 2
    texels = np.empty((height, width, 6))
    for row, cos_1 in enumerate((np.arange(height) / (height - 1)) ** 2):
        cos_2 = np.sqrt(1.0 - (1.0 - cos_1 * cos_1) / ETA_FILM**2)
        # Air on both sides: r23 = -r12 = -r, real, so with q = r^2 and phase phi
        # R = |r (1 - e^{i phi})|^2 / |1 - q e^{i phi}|^2 = q (2 - 2 cos phi) / (1 - 2 q cos phi + q^2):
        # one cosine per texel and wavelength serves s and p.
        cos_phase = np.cos((4.0 * np.pi * ETA_FILM * cos_2) * np.outer(d_nm, 1.0 / lambda_nm))
        r_s = (cos_1 - ETA_FILM * cos_2) / (cos_1 + ETA_FILM * cos_2)
        r_p = (ETA_FILM * cos_1 - cos_2) / (ETA_FILM * cos_1 + cos_2)
        for k, r in enumerate((r_s, r_p)):
            q = r * r
            with np.errstate(invalid="ignore"):  # 0/0 at grazing incidence and d = 0, where R = 1
                reflectance = q * (2.0 - 2.0 * cos_phase) / (1.0 - 2.0 * q * cos_phase + q * q)
            texels[row, :, 3 * k : 3 * k + 3] = np.nan_to_num(reflectance, nan=1.0) @ weights
    return texels


def main():
    width, height = int(sys.argv[1]), int(sys.argv[2])
    lambda_nm, weights = rgb_weights()
    started = time.perf_counter()
    texels = point_sum(width, height, lambda_nm, weights)
    print(f"{time.perf_counter() - started:.4f}")
    if "--texels" in sys.argv[3:]:
        for texel in texels.reshape(-1, 6):
            print(" ".join(f"{c:.17e}" for c in texel))


if __name__ == "__main__":
    main()
