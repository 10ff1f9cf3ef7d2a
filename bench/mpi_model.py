#!/usr/bin/env python3
"""A model of the parallel efficiency of plydem's step on many MPI ranks, from the cost
of a cell measured here (bench/mpi_scaling.sh) and stated assumptions of the network.
Prints a Markdown table for 10^3 to 10^5 cells per rank at 64 and 1024 ranks.

Assumptions (doc/performance.md, "Many ranks: a model"):
- the plate of bench/run.sh: hexahedra of degree 1 in 8 plies, each rank a square patch
  of s x s columns (cells per rank N = 8 s^2), with 8 neighbours (4 sides, 4 corners);
- halo: the rank evaluates again the cells of its neighbours that hold its nodes, one
  layer around the patch: (4 s + 4) columns of 8 cells (measured on 2 ranks: one layer,
  896 halo cells at 112 columns x 8 plies);
- ghosts: (4 s + 4) x 9 nodes, 48 bytes each (u and v) per step, in 2 x 8 messages sent
  and received, latency ALPHA, bandwidth BETA, not overlapped with the work;
- 3 sums over ranks per step (tree: log2 P stages of ALPHA_R);
- a history row every H steps: one sum and one maximum over ranks of a few values and a
  gather of the newly debonded points' numbers to rank 0 (4 trees of log2 P stages of
  ALPHA_R; the points are few per row and left out), as plydem does; beside it, for
  comparison, a row made from the state gathered on rank 0 (48 bytes a node, at BETA
  into rank 0).
usage: mpi_model.py [CELL_US] (the one-thread cost of a cell-step, microseconds)"""
import math
import sys

cell_us = float(sys.argv[1]) if len(sys.argv) > 1 else 0.165
ALPHA = 1.5e-6     # s, point-to-point latency of a cluster network (InfiniBand: 1-2 us)
BETA = 10e9        # bytes/s per link
ALPHA_R = 2e-6     # s, one stage of a small all-reduce
H = 100            # steps between history rows
NZ = 8


def efficiency(cells_per_rank, ranks, row=None):
    """row: None (the step only), "sums" (rows from sums over ranks) or "gather"."""
    s = math.sqrt(cells_per_rank / NZ)
    work = cells_per_rank * cell_us * 1e-6
    halo = (4 * s + 4) * NZ * cell_us * 1e-6
    ghosts = (4 * s + 4) * (NZ + 1)
    exchange = 2 * 8 * ALPHA + 48 * ghosts / BETA
    reduce = 3 * math.log2(ranks) * ALPHA_R
    total_nodes = cells_per_rank * ranks * (NZ + 1) / NZ
    history = {None: 0.0, "sums": 4 * math.log2(ranks) * ALPHA_R / H,
               "gather": 48 * total_nodes / BETA / H}[row]
    return work / (work + halo + exchange + reduce + history)


print("| cells per rank | ranks | efficiency (step only) | with a history row every 100 steps "
      "| had the row gathered the state |")
print("|---|---|---|---|---|")
for n in (1e3, 1e4, 1e5):
    for p in (64, 1024):
        print(f"| {n:.0e} | {p} | {100 * efficiency(n, p):.0f} % | {100 * efficiency(n, p, 'sums'):.0f} % "
              f"| {100 * efficiency(n, p, 'gather'):.0f} % |")
