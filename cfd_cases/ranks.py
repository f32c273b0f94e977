"""How many MPI ranks a case's solver gets: as many as its cells pay for.

A case is meshed on one core; once its mesh is made the runner knows its
cells and gives the solver more ranks only when each rank keeps at least
:data:`MIN_CELLS_PER_RANK` cells, and only cores that are free at that
moment with no other work waiting for them (:class:`CaseCores`).  Cases run
side by side then keep every core busy with serial solvers, which waste
nothing on talking to each other, and a big case left alone at the end of a
batch takes the cores the others gave back.
"""

from __future__ import annotations

from geomtools.cores import CorePool

__all__ = ["MIN_CELLS_PER_RANK", "CaseCores", "solver_ranks"]

#: Cells each rank of a parallel solver must keep for a second rank to pay:
#: where two ranks run an iteration at least 1.5 times faster than one (a
#: parallel efficiency of 0.75).  Measured on the hemisphere cup's ci case at
#: three sizes, 60 iterations each, serial and on two ranks, on an idle
#: 2-core machine (``python benchmarks/bench_ranks.py --sizes 2,2.8,3.5
#: --iterations 60``): 7,324 cells a rank ran 1.36 times faster (efficiency
#: 0.68), 16,765 cells 1.79 times (0.89), 34,970 cells 1.95 times (0.97);
#: 0.75 lies at 10,500 cells a rank, by a straight line between the first two.
MIN_CELLS_PER_RANK = 10_500


def solver_ranks(cells: int | None, most: int) -> tuple[int, str]:
    """Ranks for a solver of ``cells`` cells, at most ``most``, and why.

    Returns
    -------
    (int, str)
        The ranks, and a sentence giving the rule's figures.
    """
    if most <= 1:
        return 1, "1 core: the case's own count"
    if cells is None:
        return 1, "1 core: the mesh's cell count is not known"
    ranks = max(1, min(most, cells // MIN_CELLS_PER_RANK))
    if ranks == 1:
        return 1, (f"1 core: {cells:,} cells, fewer than {MIN_CELLS_PER_RANK:,} for each of 2 ranks "
                   "(a smaller case gains too little from a second rank)")
    return ranks, f"{ranks} cores: {cells:,} cells, at least {MIN_CELLS_PER_RANK:,} for each rank"


class CaseCores:
    """The cores a running case holds from a :class:`~geomtools.cores.CorePool`
    (none, and no waiting, without a pool)."""

    def __init__(self, pool: CorePool | None):
        self.pool, self.held = pool, 0

    def take(self, n: int) -> None:
        """Wait for ``n`` cores (to start on)."""
        if self.pool is not None:
            self.held += self.pool.take(n)

    def solver(self, cells: int | None, n_procs: int | None, most: int) -> tuple[int, str]:
        """The solver's ranks once the mesh is made, and why: ``n_procs``
        when given, else :func:`solver_ranks`, the extra cores only if free."""
        if n_procs:
            return n_procs, f"{n_procs} core(s), as asked"
        wanted, why = solver_ranks(cells, most)
        if self.pool is None or wanted <= self.held:
            return wanted, why
        self.held += self.pool.take_more(wanted - self.held)
        got = min(self.held, wanted)
        if got < wanted:
            why += f"; {got} free when the solver started"
        return got, why

    def give_all(self) -> None:
        """Give back every core held."""
        if self.pool is not None and self.held:
            self.pool.give(self.held)
            self.held = 0
