from ._objloc import align as align, methods as methods, scan_to_points as scan_to_points
