"""Velocity diagnostics."""

import numpy as np
import pytest

from litholab.grid import StaggeredGrid
from litholab.stokes.diagnostics import vrms


@pytest.mark.parametrize("n", [16, 64])
def test_vrms_of_the_cellular_mode(n):
    """vx = sin(pi x) cos(pi y), vy = -cos(pi x) sin(pi y): vrms = 1/sqrt(2), second order."""
    g = StaggeredGrid(n, n, width=1.0, height=1.0)
    Xx, Yx = g.family("vx").meshgrid()
    Xy, Yy = g.family("vy").meshgrid()
    v = vrms(g, np.sin(np.pi * Xx) * np.cos(np.pi * Yx), -np.cos(np.pi * Xy) * np.sin(np.pi * Yy))
    assert v == pytest.approx(1 / np.sqrt(2), abs=2.0 / n**2)


def test_vrms_rejects_wrong_shape():
    g = StaggeredGrid(4, 4, width=1.0, height=1.0)
    with pytest.raises(ValueError, match=r"vx must have shape \(4, 5\)"):
        vrms(g, np.zeros((5, 4)), np.zeros((5, 4)))


@pytest.mark.parametrize("nx, ny", [(3, 5), (8, 4)])
def test_vrms_is_exact_where_the_squared_components_are_linear(nx, ny):
    """vx = sqrt(x), vy = sqrt(y) on [0, 2] x [0, 1]: (1/A) int (x + y) dA = 1 + 1/2 at any resolution."""
    g = StaggeredGrid(nx, ny, width=2.0, height=1.0)
    Xx, _ = g.family("vx").meshgrid()
    _, Yy = g.family("vy").meshgrid()
    assert vrms(g, np.sqrt(Xx), np.sqrt(Yy)) == pytest.approx(np.sqrt(1.5), rel=1e-12)


def test_there_is_one_vrms():
    import litholab.stokes
    import litholab.thermal
    from litholab.grid import operators
    from litholab.verify import convection

    assert litholab.stokes.vrms is vrms and convection.vrms is vrms
    assert not hasattr(litholab.thermal, "vrms") and not hasattr(operators, "vrms")  # no second definition
