"""Each fluid pair once: accumulation blocks and their fixed-order reduction.

The fluid-fluid lists are half lists (:func:`solver.sph.neighbours.build_fluid_lists`: row i
holds the j > i), so a pair kernel computes the pair terms of (i, j) once and adds them to i and
to j. To do that in parallel without races and without atomics, the fluid (in cell order) is cut
into :data:`PAIR_BLOCKS` contiguous blocks of about equal work (list entries); block b owns a row
segment of a work array covering its particles and every j its lists reach (index blk[b] up to
its largest neighbour + 1: cell order keeps a neighbour within about one row of cells), and a
thread that runs block b writes only that segment. Then every particle sums its value over the
blocks that cover it, in block order.

The number of blocks is fixed, not the thread count, and each block runs its particles in index
order: the sums (and the run) are the same on any number of threads, and the same from run to run.
"""

import numpy as np

from ._numba import JIT, njit

#: blocks of the pair kernels (fixed, so that the sums do not depend on the thread count; 16
#: balances up to 16 threads; each costs about one row of cells of extra work entries)
PAIR_BLOCKS = 16
#: scheduling chunk of the block loops (``numba.parallel_chunksize``, set by the caller: set in
#: jitted code it would stop the caching): blocks are handed out one at a time, so a thread that
#: the machine deschedules (a busy laptop) holds up the step by one block, not by half of it;
#: which thread runs a block does not change its sums
BLOCK_CHUNK = 1
#: fixed cost of a particle in list entries (its own terms, the reduction), for the block split
PARTICLE_COST = 4


@njit(**JIT)
def pair_blocks(nbr, cnt, cntw, blk, off, first):
    """Fill the block starts ``blk`` (length B + 1), work offsets ``off`` (length B + 1) and
    ``first`` (length B: the first block whose work entries reach block b's particles) for the
    half lists nbr[i, :cnt[i]] (increasing j) and wall counts cntw; return off[B], the work
    length. Block b holds particles blk[b] .. blk[b+1] - 1 and writes work entries off[b] ..
    off[b+1] - 1, which stand for particles blk[b] ... blk[b] + off[b+1] - off[b] - 1; a particle
    of block b is covered by blocks first[b] ... b only."""
    n = cnt.shape[0]
    nb = blk.shape[0] - 1
    total = 0
    for i in range(n):
        total += cnt[i] + cntw[i] + PARTICLE_COST
    blk[0] = 0
    b = 1
    acc = 0
    for i in range(n):
        acc += cnt[i] + cntw[i] + PARTICLE_COST
        while b < nb and acc * nb >= b * total:
            blk[b] = i + 1
            b += 1
    while b <= nb:
        blk[b] = n
        b += 1
    off[0] = 0
    for b in range(nb):
        hi = blk[b + 1]
        for i in range(blk[b], blk[b + 1]):
            if cnt[i] > 0 and nbr[i, cnt[i] - 1] + 1 > hi:
                hi = nbr[i, cnt[i] - 1] + 1
        off[b + 1] = off[b] + hi - blk[b]
    for b in range(nb):
        first[b] = b
        for c in range(b):
            if blk[c] + off[c + 1] - off[c] > blk[b]:
                first[b] = c
                break
    return off[nb]


@njit(**JIT)
def slot(i, b, blk, off):
    """Work entry of particle i in block b, or -1 where block b does not cover i. A kernel sums
    the entries of a particle of block c over b = first[c] ... c in this order (the fixed-order
    reduction)."""
    lo = blk[b]
    if lo <= i < lo + off[b + 1] - off[b]:
        return off[b] + i - lo
    return -1


class PairBlocks:
    """The blocks of the current half lists, their work array and the per-block row scratch."""

    def __init__(self, nblocks=PAIR_BLOCKS):
        self.blk = np.zeros(nblocks + 1, np.int64)
        self.off = np.zeros(nblocks + 1, np.int64)
        self.first = np.zeros(nblocks, np.int64)
        self.work = np.empty((0, 4))
        self.tmp = np.empty((nblocks, 0, 4))

    def update(self, nbr, cnt, cntw):
        """Split for new lists (rows of width ``nbr.shape[1]``); grows the work arrays if needed."""
        total = pair_blocks(nbr, cnt, cntw, self.blk, self.off, self.first)
        if self.work.shape[0] < total:
            self.work = np.empty((int(1.2 * total) + 16, 4))
        if self.tmp.shape[1] < nbr.shape[1]:
            self.tmp = np.empty((self.blk.size - 1, nbr.shape[1], 4))

    @property
    def args(self):
        """(blk, off, first, work, tmp) as passed to the pair kernels."""
        return self.blk, self.off, self.first, self.work, self.tmp
