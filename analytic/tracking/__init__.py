"""Path tracking designed on a reduced form: desired paths, inverse dynamics, the
controllers of :mod:`analytic.tracking.control` and the closed loop around a plant."""
