"""The advection verification cases (quick mode) meet the issue's acceptance figures."""


from litholab.verify import advection


def by(records, **kw):
    return [r for r in records if all(getattr(r, k) == v for k, v in kw.items())]


def test_zalesak_markers_beat_upwind_by_four():
    recs = advection.zalesak_disk(quick=True)
    for res in {tuple(r.resolution) for r in recs}:
        (m,) = by(recs, method="markers/rk4", resolution=list(res))
        (u,) = by(recs, method="upwind", resolution=list(res))
        assert m.metric == "misclassified_area" and m.error < 0.25 * u.error
        assert m.error < 0.1 * m.extra["disk_area"]  # the disk survives one revolution


def test_rotation_orders():
    recs = advection.rotation_order(quick=True)
    for scheme, order in (("euler", 1), ("rk2", 2), ("rk4", 4)):
        orders = [r.order for r in by(recs, method=f"markers/{scheme}") if r.order is not None]
        assert len(orders) >= 2
        assert all(abs(o - order) < 0.3 for o in orders), (scheme, orders)


def test_clustering_conservative_scheme_leaves_fewer_empty_cells():
    recs = advection.clustering(quick=True)
    (b,) = by(recs, method="markers/rk4/bilinear")
    (c,) = by(recs, method="markers/rk4/conservative")
    assert b.extra["empty_cells"] > 0  # the flow is strong enough to show the effect
    assert c.extra["empty_cells"] < b.extra["empty_cells"]
    assert b.extra["markers_lost"] == 0 and c.extra["markers_lost"] == 0  # impermeable walls hold
    for r in (b, c):
        assert r.extra["min_per_cell"] <= 16 <= r.extra["max_per_cell"]


def test_inflow_keeps_minimum_and_enters_the_right_material():
    (r,) = advection.inflow(quick=True)
    assert r.extra["min_per_cell"] >= r.extra["required_min"] == 5
    assert r.extra["travel_cells"] >= 20
    assert r.extra["wrong_material_beyond_one_cell"] == 0 and r.extra["wrong_temperature"] == 0
    assert r.error < 0.5 * r.extra["h"]  # the front sits within half a cell of u t
    assert r.extra["min_per_cell_before_population"] < 5  # population control had work to do
