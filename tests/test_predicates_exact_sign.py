"""The exact fallback of the predicates returns a float with the exact sign (regression: it once raised)."""

import numpy as np

from topochannel.predicates import incircle, orient2d


def test_orient2d_nearly_collinear_uses_exact_sign():
    # c lies just above the line y = x / 3 (its y is the double after 0.1): float arithmetic cannot tell.
    c = [0.3, np.nextafter(0.1, 1.0)]
    d = orient2d([0.0, 0.0], [3.0, 1.0], c)
    assert isinstance(float(d), float) and d > 0
    assert orient2d([0.0, 0.0], [3.0, 1.0], [0.3, np.nextafter(0.1, 0.0)]) < 0


def test_incircle_nearly_cocircular_uses_exact_sign():
    # d just inside / just outside the unit circle through a, b, c (counter-clockwise).
    a, b, c = [1.0, 0.0], [0.0, 1.0], [-1.0, 0.0]
    inside = [0.0, np.nextafter(-1.0, 0.0)]
    outside = [0.0, np.nextafter(-1.0, -2.0)]
    assert incircle(a, b, c, inside) > 0
    assert incircle(a, b, c, outside) < 0


def test_tiny_coordinates_keep_their_exact_sign():
    # Products of 1e-200 underflow to 0 in floats; the sign must still be the exact one.
    from topochannel.predicates import orient2d

    assert orient2d([1e-200, 0.0], [0.0, 1e-200], [0.0, 0.0]) > 0
    assert orient2d([0.0, 1e-200], [1e-200, 0.0], [0.0, 0.0]) < 0
