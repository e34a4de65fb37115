"""A Model with markers has population control by default; None turns it off; bad values are refused."""

import numpy as np
import pytest

from litholab.grid import StaggeredGrid
from litholab.markers import MarkerSwarm, PopulationControl
from litholab.materials import load_materials
from litholab.model import Model, PrescribedFlow, default_population


def _shear_model(**kwargs):
    """Markers in a steady shear flow along the bottom wall that empties the lower-left cells."""
    g = StaggeredGrid(8, 8, width=1.0, height=1.0)
    sw = MarkerSwarm.regular(g, 16, seed=1)
    vx = np.full(g.shape("vx"), 1e-3)
    vx[:, 0] = 0.0                               # nothing enters through the left wall
    vy = np.zeros(g.shape("vy"))
    return Model(g, sw, load_materials(["basement"]), stokes=PrescribedFlow(vx, vy), courant=0.5, **kwargs)


def test_a_default_model_keeps_every_cell_filled_and_none_turns_it_off():
    model = _shear_model()
    assert isinstance(model.population, PopulationControl)
    assert (model.population.per_cell, model.population.min_per_cell, model.population.max_per_cell) == (16, 6, 32)
    for _ in range(40):
        model.step(100.0)
    from litholab.markers import markers_per_cell

    counts = markers_per_cell(model.state.grid, model.markers.x, model.markers.y)
    assert counts.min() >= 6
    off = _shear_model(population=None)
    assert off.population is None
    for _ in range(40):
        off.step(100.0)
    assert markers_per_cell(off.state.grid, off.markers.x, off.markers.y).min() < 6   # the left column empties


def test_default_population_follows_the_initial_markers_and_bad_values_are_refused():
    g = StaggeredGrid(4, 4, width=1.0, height=1.0)
    p = default_population(g, MarkerSwarm.regular(g, 36))
    assert (p.per_cell, p.min_per_cell) == (36, 13)
    with pytest.raises(ValueError, match="population must be a PopulationControl, 'default' or None"):
        _shear_model(population="auto")
    with pytest.raises(TypeError, match="population must be a PopulationControl, 'default' or None"):
        _shear_model(population=16)
