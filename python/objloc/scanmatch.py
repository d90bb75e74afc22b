"""2-D scan matching: ICP (point-to-point, point-to-line), correlative branch and bound, and
the hybrid-map paper's stochastic scan matching (SSM, Eq. 17-28).

``align(reference, current, method="icp-p2l", initial=None, seed=0)`` returns an
``objloc.Match`` whose ``pose`` maps current points into the reference frame; ``methods()``
lists the method names; ``scan_to_points(ranges, angle_min, angle_increment, ...)`` turns a
range scan into the (M, 2) points ``align`` takes.
"""

from ._objloc import align, methods, scan_to_points

__all__ = ["align", "methods", "scan_to_points"]
