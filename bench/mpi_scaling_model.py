#!/usr/bin/env python3
"""A model of one run shared among MPI ranks on a 64-core node and on 8 such
nodes, built from what was measured on this project's two cores
(bench/mpi-scaling/: chute-mpi-peer's and chute-lammps-peer's lines) and
from typical published network figures. It is a model, not a measurement:
BENCHMARKS.md ("One run over MPI ranks") says what it leaves out.

Per step and rank:
  compute = t_c (n_own + alpha n_ghost), and a node streams at most its
            memory bandwidth: n_node * 430 B / B_node (the step's traffic
            per particle, BENCHMARKS.md);
  comm    = n_peers (L + 72 B n_ghost / n_peers / B)    ghost updates
          + 3 allreduces of 2 ceil(log2 P) (L + s / B)   sanity, list
            validity (6 doubles per layer), largest overlap
          + waiting: the fraction of the 2-rank step measured beyond the
            model's own terms, kept as a fraction of compute.
t_c is one core's time per particle-step (1 thread, N = 6000, paper
setting); alpha is fitted to the 2-rank run, so that it holds the ghosts'
pair work and the two cores' shared memory.

Usage: bench/mpi_scaling_model.py [FIGURES_DIR]   (default bench/mpi-scaling)
"""
import math
import pathlib
import re
import sys

HALO = 1.05          # d: the largest diameter plus the paper's skin 0.05
GHOST_BYTES = 72     # position, velocity, spin per ghost and step
TRAFFIC = 430.0      # bytes of memory traffic per particle-step
LAYER_DOUBLES = 6    # the list validity's box per layer, reduced each step

NETWORKS = {  # latency [s], bandwidth [B/s]: typical published figures
    "shared memory (within a node)": (0.5e-6, 5e9),
    "InfiniBand HDR100": (1.5e-6, 12e9),
    "10 GbE (TCP)": (25e-6, 1.1e9),
}
NODE_CORES = 64
NODE_BANDWIDTH = 200e9  # B/s: a two-socket server's memory, all channels busy


def fields(line):
    return dict(re.findall(r"(\w+)=(\S+)", line))


def best(path):
    lines = [fields(l) for l in path.read_text().splitlines() if l.startswith("chute ")]
    return max(lines, key=lambda f: float(f["particle_steps_per_s"]))


def grid(ranks, lx, ly):
    """The grid cutting the least, as DomainGrid::for_ranks, with domains at least 2 halos wide."""
    best_cut, choice = math.inf, None
    for nx in range(ranks, 0, -1):
        if ranks % nx:
            continue
        ny = ranks // nx
        if lx / nx < 2 * HALO or ly / ny < 2 * HALO:
            continue
        cut = (nx * ly if nx > 1 else 0) + (ny * lx if ny > 1 else 0)
        if cut < best_cut:
            best_cut, choice = cut, (nx, ny)
    return choice


def ghosts(sigma, a, b, nx, ny):
    wa = 2 * HALO if nx > 1 else 0.0
    wb = 2 * HALO if ny > 1 else 0.0
    return sigma * ((a + wa) * (b + wb) - a * b)


def peers(nx, ny):
    return (2 if nx > 1 else 0) + (2 if ny > 1 else 0) + (4 if nx > 1 and ny > 1 else 0)


def step_time(n, lx, ly, height, ranks, t_c, alpha, wait, network, ranks_per_node):
    nx, ny = grid(ranks, lx, ly)
    a, b = lx / nx, ly / ny
    sigma = n / (lx * ly)
    own, g = n / ranks, ghosts(sigma, a, b, nx, ny)
    compute = t_c * (own + alpha * g)
    node_floor = min(ranks, ranks_per_node) * (own + g) * TRAFFIC / NODE_BANDWIDTH
    compute = max(compute, node_floor)
    latency, bandwidth = network
    k = peers(nx, ny)
    comm = k * latency + GHOST_BYTES * g / bandwidth if ranks > 1 else 0.0
    layers = height / (0.25 * 1.0)
    hops = 2 * math.ceil(math.log2(ranks)) if ranks > 1 else 0
    comm += hops * (3 * latency + LAYER_DOUBLES * 8 * layers / bandwidth)
    return compute * (1 + (wait if ranks > 1 else 0.0)) + comm, compute, comm, (nx, ny), own, g


def main(figures):
    one = best(figures / "n6000-one-chute-lines.txt")
    shared = best(figures / "n6000-ranks-chute-lines.txt")
    n = int(one["particles"])
    t_c = 1.0 / float(one["particle_steps_per_s"])  # per particle-step on one core
    t2 = n / float(shared["particle_steps_per_s"])
    f2 = float(shared["communication_fraction"])
    g2 = float(shared["ghosts_per_rank"])
    alpha = (t2 * (1 - f2) / t_c - n / 2) / g2
    # The 2-rank run's communication beyond the model's terms (shared memory): waiting.
    _, compute2, comm2, *_ = step_time(n, 20, 10, 30, 2, t_c, alpha, 0.0, NETWORKS["shared memory (within a node)"], 64)
    wait = max(0.0, (t2 * f2 - comm2) / compute2)
    print(f"measured (N = {n}, 20 x 10 d, paper setting, this machine): t_c = {t_c * 1e9:.1f} ns per "
          f"particle-step on one core; on 2 ranks {t2 * 1e6:.0f} us per step, {f2:.1%} in MPI calls, "
          f"{g2:.0f} ghosts per rank")
    print(f"fitted: alpha = {alpha:.2f} (a ghost's share of a particle's work), waiting = {wait:.1%} of compute "
          f"(the 2-rank MPI time beyond the model's {comm2 * 1e6:.1f} us)")
    print("THIS IS A MODEL: measured on 2 cores, extrapolated with published network figures.\n")

    def table(title, cases, network_name, ranks_per_node, weak=False):
        network = NETWORKS[network_name]
        print(f"{title} ({network_name})")
        print(f"{'ranks':>6} {'grid':>7} {'own':>9} {'ghosts':>8} {'compute us':>11} {'comm us':>8} "
              f"{'step us':>8} {'speed-up':>9} {'efficiency':>10}")
        base = None
        for ranks, (nn, lx, ly, h) in cases:
            t, compute, comm, (nx, ny), own, g = step_time(nn, lx, ly, h, ranks, t_c, alpha, wait, network,
                                                          ranks_per_node)
            if base is None:
                base = (ranks, t)
            # Strong: the same pile sooner; weak: a pile as many times larger in the same time.
            efficiency = base[1] / t if weak else base[0] * base[1] / t / ranks
            print(f"{ranks:6d} {f'{nx}x{ny}':>7} {own:9.0f} {g:8.0f} {compute * 1e6:11.1f} {comm * 1e6:8.1f} "
                  f"{t * 1e6:8.1f} {efficiency * ranks:9.1f} {efficiency:10.0%}")
        print()

    long_base = (114592, 200.0, 10.0, 51.0)
    table("Strong scaling, the paper's long base (N = 114592, 200 x 10 d), one 64-core node",
          [(p, long_base) for p in (1, 2, 4, 8, 16, 32, 64)], "shared memory (within a node)", NODE_CORES)
    wide = (10_000_000, 580.0, 580.0, 30.0)
    for name in ("InfiniBand HDR100", "10 GbE (TCP)"):
        table("Strong scaling, a wide chute (N = 1e7, 580 x 580 d), 1-8 nodes of 64 ranks (speed-up from 64)",
              [(p, wide) for p in (64, 128, 256, 512)], name, NODE_CORES)
    weak = [(p, (6000 * p, 20.0 * p, 10.0, 30.0)) if p <= 8 else
            (p, (6000 * p, 20.0 * math.sqrt(p * 2), 10.0 * math.sqrt(p / 2), 30.0)) for p in (1, 2, 8, 64, 512)]
    table("Weak scaling, 6000 particles per rank (h ~ 30 d), up to 8 nodes", weak, "InfiniBand HDR100", NODE_CORES,
          weak=True)


if __name__ == "__main__":
    main(pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else "bench/mpi-scaling"))
