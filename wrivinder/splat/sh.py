"""Real spherical harmonics up to degree 3, in the layout of the reference 3DGS code
(colour = SH(view direction) + 0.5; f_dc is the degree-0 coefficient)."""

import torch

C0 = 0.28209479177387814
C1 = 0.4886025119029199
C2 = (1.0925484305920792, -1.0925484305920792, 0.31539156525252005, -1.0925484305920792, 0.5462742152960396)
C3 = (-0.5900435899266435, 2.890611442640554, -0.4570457994644658, 0.3731763325901154, -0.4570457994644658,
      1.445305721320277, -0.5900435899266435)


def num_coeffs(degree: int) -> int:
    return (degree + 1) ** 2


def rgb_to_sh0(rgb: torch.Tensor) -> torch.Tensor:
    return (rgb - 0.5) / C0


def sh_to_rgb(coeffs: torch.Tensor, dirs: torch.Tensor, degree: int) -> torch.Tensor:
    """coeffs (N, K, 3) with K >= (degree+1)^2, dirs (N, 3) unit -> rgb (N, 3), clamped at 0."""
    result = C0 * coeffs[:, 0]
    if degree >= 1:
        x, y, z = dirs[:, 0:1], dirs[:, 1:2], dirs[:, 2:3]
        result = result - C1 * y * coeffs[:, 1] + C1 * z * coeffs[:, 2] - C1 * x * coeffs[:, 3]
        if degree >= 2:
            xx, yy, zz, xy, yz, xz = x * x, y * y, z * z, x * y, y * z, x * z
            result = (result + C2[0] * xy * coeffs[:, 4] + C2[1] * yz * coeffs[:, 5]
                      + C2[2] * (2 * zz - xx - yy) * coeffs[:, 6] + C2[3] * xz * coeffs[:, 7]
                      + C2[4] * (xx - yy) * coeffs[:, 8])
            if degree >= 3:
                result = (result + C3[0] * y * (3 * xx - yy) * coeffs[:, 9] + C3[1] * xy * z * coeffs[:, 10]
                          + C3[2] * y * (4 * zz - xx - yy) * coeffs[:, 11]
                          + C3[3] * z * (2 * zz - 3 * xx - 3 * yy) * coeffs[:, 12]
                          + C3[4] * x * (4 * zz - xx - yy) * coeffs[:, 13] + C3[5] * z * (xx - yy) * coeffs[:, 14]
                          + C3[6] * x * (xx - 3 * yy) * coeffs[:, 15])
    return torch.clamp(result + 0.5, min=0.0)


def sh_basis(dirs: torch.Tensor, degree: int) -> torch.Tensor:
    """(N, K) values of each SH coefficient's basis function at unit ``dirs`` (N, 3), exactly
    as :func:`sh_to_rgb` weighs them (a small unit coefficient each, so the clamp never acts)."""
    k_total, unit = num_coeffs(degree), 0.1
    basis = torch.empty((len(dirs), k_total), dtype=dirs.dtype)
    for k in range(k_total):
        coeffs = torch.zeros((len(dirs), k_total, 3), dtype=dirs.dtype)
        coeffs[:, k, 0] = unit
        basis[:, k] = (sh_to_rgb(coeffs, dirs, degree)[:, 0] - 0.5) / unit
    return basis
