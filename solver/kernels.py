"""Weight functions W(r) of MPS, by name.

Every kernel takes distances ``r`` and an effective radius ``re`` (both in m,
any array module) and returns W >= 0, zero for r >= re.
"""

from __future__ import annotations

from .registry import registry

KERNELS, _register = registry()


def register_kernel(name: str, code: int):
    """Register a weight function by ``name`` with its id ``code`` in the CUDA kernels
    (``KERNEL_ID`` in solver/cuda/mps_common.cuh): ids are explicit, so adding one renumbers nothing."""
    def deco(f):
        f.code = code
        return _register(name)(f)
    return deco


@register_kernel("tian_wan", code=1)
def tian_wan_kernel(r, re, xp=None):
    """Eq. (3) of Tian & Wan (MPSGPU-SJTU): W = re / (0.85 r + 0.15 re) - 1 for r < re.

    Non-singular at r = 0 (W(0) = 1/0.15 - 1 = 5.67), monotonically decreasing,
    W(re) = 0.  Dimensionless.
    """
    w = re / (0.85 * r + 0.15 * re) - 1.0
    return w * (r < re)


@register_kernel("koshizuka", code=0)
def koshizuka_kernel(r, re, xp=None):
    """The original MPS kernel (Koshizuka & Oka 1996): W = re / r - 1 for r < re.

    Singular at r = 0; distances are floored at 1e-3 re to keep it finite.
    """
    rr = r * (r > 1e-3 * re) + 1e-3 * re * (r <= 1e-3 * re)
    return (re / rr - 1.0) * (r < re)


@register_kernel("tian_wan_smooth", code=2)
def tian_wan_smooth_kernel(r, re, xp=None):
    """Eq. (3) made smooth at the support's edge, after Shakibaeinia & Jin (2010):
    W = re / s + s / re - 2 with s = 0.85 r + 0.15 re, for r < re.

    W(re) = 0 and dW/dr(re) = 0, so a neighbour that crosses r = re changes no operator's rate of change
    in a jump; non-singular at r = 0 (W(0) = 1/0.15 + 0.15 - 2 = 4.82), monotonically decreasing.
    Dimensionless.
    """
    s = 0.85 * r + 0.15 * re
    w = (re - s) ** 2 / (s * re)   # = re / s + s / re - 2, without its cancellation near r = re
    return w * (r < re)


def wendland_c2(r, h, xp=None):
    """Wendland's C2 function of support h, scaled to 1 at r = 0: W = (1 - q)^4 (1 + 4 q), q = r / h < 1.

    Not one of MPS's weight functions (not in KERNELS): the smooth density estimate that
    numerics.density_term_estimate = 'wendland' sums (:func:`solver.operators.wendland_density`).
    Smooth to its second derivative and flat at r = 0, so that a particle's sum depends on its neighbours'
    distances much less than eq. 3's sum does at the same density.  Dimensionless.
    """
    q = r / h
    q = q * (q < 1.0) + 1.0 * (q >= 1.0)
    return (1.0 - q) ** 4 * (1.0 + 4.0 * q)


def kernel_code(name: str) -> int:
    """Integer id of a kernel for the CUDA kernels (``KERNEL_ID`` in mps_common.cuh)."""
    return KERNELS[name].code
