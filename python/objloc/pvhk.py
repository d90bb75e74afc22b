"""PVHK, the Partial View Heat Kernel descriptor of GLSOR-3D (Sec. IV), and its distance.

``describe(view, intrinsics=None, *, config=None, pixel_angle=None)`` computes a descriptor
from a depth image, an organized cloud or a point cloud; ``distance(a, b)`` is ρ, the
Modified Hausdorff distance of Eq. 7; ``default_config()`` the parameters as a dict.
"""

from ._objloc import default_config, describe, distance

__all__ = ["default_config", "describe", "distance"]
