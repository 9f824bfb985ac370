"""The plugin across MPI ranks: contact history must travel with the atoms
(exchange) and with the contacts across processor boundaries."""
import pytest

from decks.verification import run_binary, run_block, two_type_materials


@pytest.mark.parametrize("grid", ["1 2 1", "2 1 1"])
def test_dense_block_same_on_two_ranks(tmp_path, grid):
    serial = run_block(tmp_path / "np1", np_ranks=1, processors="* * *", nsteps=1500)
    par = run_block(tmp_path / "np2", np_ranks=2, processors=grid, nsteps=1500)
    assert serial["natoms"] == par["natoms"] > 500
    assert serial["ke"] < 0.9 * 0.5 * 810 * 1.57e-4 * 1.0       # the impact dissipated energy
    for key in ("ke", "rke", "vx"):
        assert par[key] == pytest.approx(serial[key], rel=1e-8, abs=1e-14), key
    assert par["contacts"] == pytest.approx(serial["contacts"], rel=0.02)


@pytest.mark.parametrize("alpha", [0.0, 0.3])
def test_collision_crossing_processor_boundary(tmp_path, alpha):
    """The pair drifts across y = 0 (the 1 2 1 boundary) during the contact,
    so the contact moves between ranks and is rebuilt there with its history."""
    m = two_type_materials(e_n=0.5, alpha_c=alpha)
    kw = dict(target="grain", v_impact_m_s=1.0, materials=m, drift_m_s=20.0, box_m=0.05,
              dt_fraction=0.02)
    serial = run_binary(tmp_path / "np1", **kw)
    par = run_binary(tmp_path / "np2", np_ranks=2, processors="1 2 1", **kw)
    assert par["restitution"] == pytest.approx(serial["restitution"], rel=1e-9)
    assert serial["restitution"] > 0.3


@pytest.mark.parametrize("tangential", ["walton_coulomb", "history"])
def test_runs_in_chunks_equal_one_run(tmp_path, tangential):
    """A run's set-up pass recomputes the forces without updating the contact
    history; it must give the forces of the step before, so that a deck run in
    chunks (the cannon's feed exclusion, a resumed restart) is the same
    trajectory as one run.  1500 steps of the dense block impact, in 1 and 3 runs."""
    one = run_block(tmp_path / "one", nsteps=1500, tangential_model=tangential)
    three = run_block(tmp_path / "three", nsteps=1500, chunks=3, tangential_model=tangential)
    assert one["contacts"] > 100
    for key in ("ke", "rke", "vx"):
        assert three[key] == pytest.approx(one[key], rel=1e-10, abs=1e-15), key
