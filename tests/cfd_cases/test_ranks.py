"""The rule giving a case's solver its ranks, and the cores a case holds."""

from cfd_cases.ranks import MIN_CELLS_PER_RANK, CaseCores, solver_ranks
from geomtools.cores import CorePool


def test_a_small_case_runs_serial_and_says_why():
    ranks, why = solver_ranks(MIN_CELLS_PER_RANK * 2 - 1, most=4)
    assert ranks == 1
    assert f"{MIN_CELLS_PER_RANK * 2 - 1:,} cells" in why and f"{MIN_CELLS_PER_RANK:,}" in why


def test_a_big_case_gets_a_rank_for_each_share_of_cells_up_to_its_own_count():
    assert solver_ranks(MIN_CELLS_PER_RANK * 2, most=4)[0] == 2
    assert solver_ranks(MIN_CELLS_PER_RANK * 3 + 5, most=4)[0] == 3
    assert solver_ranks(MIN_CELLS_PER_RANK * 100, most=4)[0] == 4
    assert solver_ranks(MIN_CELLS_PER_RANK * 100, most=1) == (1, "1 core: the case's own count")


def test_an_unknown_cell_count_runs_serial():
    assert solver_ranks(None, most=2) == (1, "1 core: the mesh's cell count is not known")


def test_a_case_takes_more_cores_only_when_they_are_free():
    pool = CorePool(2)
    cores = CaseCores(pool)
    cores.take(1)
    other = CorePool.take(pool, 1)  # another case holds the second core
    ranks, why = cores.solver(MIN_CELLS_PER_RANK * 2, None, most=2)
    assert other == 1 and ranks == 1 and "1 free when the solver started" in why
    pool.give(1)
    cores.give_all()
    assert pool.free == 2
    cores = CaseCores(pool)
    cores.take(1)
    assert cores.solver(MIN_CELLS_PER_RANK * 2, None, most=2)[0] == 2
    assert pool.free == 0
    cores.give_all()
    assert pool.free == 2


def test_asked_cores_are_given_as_asked():
    assert CaseCores(None).solver(10, 3, most=1) == (3, "3 core(s), as asked")
    # Without a pool the rule alone decides.
    assert CaseCores(None).solver(MIN_CELLS_PER_RANK * 2, None, most=2)[0] == 2
