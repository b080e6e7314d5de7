"""SBMPO reference-problem benchmark: cost, expansions, vertices, plan time, status.

Usage::

    python benchmarks/planner.py                # all cases, 5 runs each
    python benchmarks/planner.py --cases B,D --repeats 11
    python benchmarks/planner.py --weights 1,1.2     # exact A* and weighted A* (w = 1.2)
    python benchmarks/planner.py --backend python,compiled --repeats 9   # side by side
    python benchmarks/planner.py --quantum on,off    # with and without the cost quantum
    python benchmarks/planner.py --fresh on,off --weights 1   # fresh problems, then repeats
    python benchmarks/planner.py --cases A,B,C,D --cpp /tmp/sbmpo-side-by-side/sbmpo_driver \
        --rounds 5 --repeats 10 --fresh on,off     # side by side with the C++ library
    python benchmarks/planner.py --pin 0 ...      # both sides on CPU 0 (see --help)

Each case is a named entry of ``CASES`` (a builder returning ``(Problem, PlannerConfig)`` and
the C++ reference figures of shared/benchmarks/planner-problems.md). Other modules add cases
with ``CASES.append(Case(...))`` (e.g. problem E, the XRL hexapod field).

Timings are wall-clock plan times of this Python implementation (and the process CPU time of
the best run); on a shared machine they are noisy, so the median and the best of ``--repeats``
runs are printed. ``w`` is the heuristic weight: 1 is optimal A*, ``w > 1`` weighted A* (cost at
most ``w`` times the lattice optimum).

``--backend`` runs each case with the given search implementations (``PlannerConfig.backend``:
``auto``, ``python``, ``compiled``); ``backend`` in the table is the one that actually ran
(``auto`` falls back to Python where the compiled kernel does not fit). ``cold ms`` is the first
call of a backend in this process (for ``compiled``: numba's import and the kernel's compile or
on-disk cache load, then the search); ``fresh ms`` is one plan of a newly built problem once the
backend is warm (per-problem set-up such as the Ackermann car's edge-shape table included);
the other timings are repeated plans of one problem object; ``x C++`` is the median plan time
over the C++ reference time of ``shared/benchmarks/planner-problems.md`` (a figure measured
elsewhere: an order of magnitude, not a side-by-side run). With ``--fresh on`` every timed
run plans a problem built afresh by the case's builder (the build itself untimed, as a user
who makes a new problem per query; for problem C the car's edge-shape table is then rebuilt
inside each plan); ``--fresh on,off`` gives both rows (``fresh`` column: ``y``/``n``).

``--cpp DRIVER`` runs the C++ SBMPO library on cases A-D side by side (the driver of
``benchmarks/cpp_sbmpo_driver.cpp``, built by ``benchmarks/cpp_sbmpo.sh`` from a checkout of
the library): each of ``--rounds`` rounds plans ``--repeats`` times here, then runs the library
``--repeats`` times in one process, timed by its own clock (``SearchResults::time_us``: the
search and its path, as ``plan_time_s`` here). ``C++here`` is the median of its runs, ``x
here`` our median over it, ``rounds`` the range of the per-round ratios, ``x best`` our
best run over its best (less sensitive to a loaded machine's preemptions); ``C++cost`` and
``C++exp`` are its cost and expansions (its heuristic is not admissible on A and B and its
goal test differs, see the driver). ``wall ms`` is the median wall time of the whole
``plan()`` call (``plan_time_s`` starts after the facade's first lines, the compiled
backend's one-time load in a process included, and ends before the result object is wrapped,
a few microseconds; the dense edges of ``PlanResult.edges`` are built on first use, outside
both), ``x wall`` that over the library's median.

``q`` is ``PlannerConfig.cost_quantum``: ``--quantum on`` runs the cases as defined (problems
A-D declare the common step of their edge costs, which lets the exact search round its
heuristic up), ``off`` with ``cost_quantum = 0``.
"""

from __future__ import annotations

import argparse
import dataclasses
import itertools
import os
import statistics
import subprocess
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass

from locopower.planning import plan
from locopower.planning.scenarios.reference import (
    PROBLEM_A_RESOLUTIONS_M,
    problem_a,
    problem_b,
    problem_c,
    problem_d,
)


@dataclass(frozen=True)
class Case:
    """One benchmark row: a builder and the C++ reference figures (``None`` where not given)."""

    name: str
    build: Callable
    ref_cost: float | None = None
    ref_expansions: int | None = None
    ref_time_ms: float | None = None
    cpp: str | None = None  # the case's name for benchmarks/cpp_sbmpo_driver.cpp (``--cpp``)


_A_REFS = {0.10: (15.03, 26258, 170), 0.20: (14.92, 7650, 36), 0.25: (15.09, 4380, 19),
           0.30: (15.32, 3426, 15)}  # fmt: skip

CASES: list[Case] = [
    Case(
        f"A r={r:.2f}",
        (lambda r=r: problem_a(r)),
        *_A_REFS.get(r, (None, None, None)),
        cpp=f"A{r:.2f}",
    )
    for r in PROBLEM_A_RESOLUTIONS_M
]
CASES += [
    Case("B", problem_b, 8.43, 706, 1.4, cpp="B"),
    Case("C", problem_c, 7.0, 1250, 3.5, cpp="C"),
    Case("D", problem_d, 6.5, 2397, 5.0, cpp="D"),
]


def _scenario_case(scenario: str, cost: str) -> Callable:
    """Builder of a built-in scenario's problem (problem E: the XRL hexapod field)."""

    def build():
        from locopower.planning.scenarios.loading import load_scenario
        from locopower.planning.scenarios.running import build_problem, planner_config

        scen = load_scenario(scenario)
        return build_problem(scen, cost), planner_config(scen, cost)

    return build


# Problem E (defined by this project, planning/scenarios/E.yaml): no C++ reference figures.
CASES += [
    Case("E energy", _scenario_case("E", "energy")),
    Case("E dist", _scenario_case("E", "distance")),
]


def _fmt(v, spec):
    return "-" if v is None else format(v, spec)


def _die(message: str) -> None:
    """One ``Error:`` line on stderr, exit status 2."""
    print(f"Error: {message}", file=sys.stderr)
    raise SystemExit(2)


def run_cpp(driver: str, name: str, repeats: int) -> list[dict]:
    """``repeats`` runs of the C++ library on case ``name`` (one process of
    benchmarks/cpp_sbmpo_driver.cpp): per run its own timer [ms], cost and expansions."""
    proc = subprocess.run(
        [driver, name, str(repeats)], capture_output=True, text=True, check=False, timeout=600
    )
    runs = []
    try:
        for line in proc.stdout.splitlines():
            case, _, time_us, cost, iterations, exit_code, _ = line.split()
            runs.append(
                {"ms": int(time_us) / 1e3, "cost": float(cost), "expansions": int(iterations),
                 "exit": int(exit_code)}
            )  # fmt: skip
            if case != name:
                raise ValueError(f"case {case!r}")
    except ValueError as exc:
        _die(f"--cpp {driver}: unexpected output line {line!r} ({exc}); build the driver "
             "with benchmarks/cpp_sbmpo.sh")  # fmt: skip
    if proc.returncode != 0 or len(runs) != repeats:
        _die(
            f"--cpp {driver} {name} {repeats} exited with {proc.returncode} after "
            f"{len(runs)} of {repeats} runs ({proc.stderr.strip()[:200]!r}); build the driver "
            "with benchmarks/cpp_sbmpo.sh"
        )
    return runs


def run(
    cases: list[Case],
    repeats: int,
    weights=(1.0,),
    backends=("auto",),
    quanta=("on",),
    fresh_modes=("off",),
    cpp: str | None = None,
    rounds: int = 1,
) -> list[dict]:
    """Plan each case ``repeats`` times per heuristic weight, backend, quantum setting and
    fresh mode (``"on"``: a newly built problem per run), in ``rounds`` rounds; with ``cpp``
    (the side-by-side driver) each round's plans are followed by ``repeats`` runs of the C++
    library on the same case."""
    rows = []
    cold_done: set[str] = set()
    for case in cases:
        problem, base_config = case.build()
        for w, backend, q, fm in itertools.product(weights, backends, quanta, fresh_modes):
            if q == "off" or base_config.cost_quantum == 0:
                if q == "on" and "off" in quanta:
                    continue  # the case has no quantum: the "off" row says it all
                quantum = 0.0
            else:
                quantum = base_config.cost_quantum
            config = dataclasses.replace(
                base_config, heuristic_weight=float(w), backend=backend, cost_quantum=quantum
            )
            cold = None
            if backend not in cold_done:
                t = time.perf_counter()
                plan(problem, config)
                cold = 1e3 * (time.perf_counter() - t)
                cold_done.add(backend)
            fresh = plan(case.build()[0], config).plan_time_s * 1e3
            times, walls, cpus, cpp_runs, round_ratios = [], [], [], [], []
            for _ in range(rounds):
                ours = []
                for _ in range(repeats):
                    p = case.build()[0] if fm == "on" else problem
                    c0 = time.process_time()
                    w0 = time.perf_counter()
                    result = plan(p, config)
                    walls.append(1e3 * (time.perf_counter() - w0))
                    cpus.append(time.process_time() - c0)
                    ours.append(result.plan_time_s * 1e3)
                times += ours
                if cpp and case.cpp:
                    theirs = run_cpp(cpp, case.cpp, repeats)
                    cpp_runs += theirs
                    round_ratios.append(
                        statistics.median(ours) / statistics.median(r["ms"] for r in theirs)
                    )
            rows.append(
                {
                    "case": case.name,
                    "w": float(w),
                    "q": quantum,
                    "fresh": fm == "on",
                    "fresh_ms": fresh,
                    "backend": result.backend,
                    "cold_ms": cold,
                    "status": result.status.value,
                    "cost": result.cost,
                    "edges": result.n_edges,
                    "expansions": result.expansions,
                    "vertices": result.vertices,
                    "median_ms": statistics.median(times),
                    "wall_ms": statistics.median(walls),
                    "best_ms": min(times),
                    "cpu_ms": 1e3 * min(cpus),
                    "us_per_exp": 1e3 * min(times) / max(result.expansions, 1),
                    "ref": case,
                    "cpp_ms": statistics.median(r["ms"] for r in cpp_runs) if cpp_runs else None,
                    "cpp_best_ms": min(r["ms"] for r in cpp_runs) if cpp_runs else None,
                    "cpp_cost": cpp_runs[-1]["cost"] if cpp_runs else None,
                    "cpp_expansions": cpp_runs[-1]["expansions"] if cpp_runs else None,
                    "round_ratios": round_ratios,
                }
            )
    return rows


def print_table(rows: list[dict]) -> None:
    """Print the rows with the C++ reference figures beside them."""
    head = (
        f"{'case':9s} {'w':>4s} {'q':>5s} {'fresh':5s} {'backend':8s} {'status':15s} "
        f"{'cost':>7s} {'C++':>6s} "
        f"{'edges':>5s} "
        f"{'expans.':>8s} {'C++':>6s} {'vertices':>8s} {'median ms':>9s} {'best ms':>8s} "
        f"{'cpu ms':>7s} {'C++ ms':>6s} {'x C++':>5s} {'us/exp':>6s} {'fresh ms':>8s} "
        f"{'cold ms':>8s} {'C++here':>7s} {'x here':>6s} {'rounds':>11s} {'x best':>6s} "
        f"{'C++cost':>7s} "
        f"{'C++exp':>6s} {'wall ms':>7s} {'x wall':>6s}"
    )
    print(head)
    print("-" * len(head))
    for r in rows:
        ref = r["ref"]
        ratio = r["median_ms"] / ref.ref_time_ms if ref.ref_time_ms else None
        print(
            f"{r['case']:9s} {r['w']:4.2g} {r['q']:5.3g} {'y' if r['fresh'] else 'n':5s} "
            f"{r['backend']:8s} {r['status']:15s} "
            f"{r['cost']:7.3f} "
            f"{_fmt(ref.ref_cost, '6.2f')} {r['edges']:5d} {r['expansions']:8d} "
            f"{_fmt(ref.ref_expansions, '6d')} {r['vertices']:8d} {r['median_ms']:9.1f} "
            f"{r['best_ms']:8.1f} {r['cpu_ms']:7.1f} {_fmt(ref.ref_time_ms, '6.1f')} "
            f"{_fmt(ratio, '5.2f')} "
            f"{r['us_per_exp']:6.1f} {r['fresh_ms']:8.1f} {_fmt(r['cold_ms'], '8.1f')} "
            f"{_fmt(r['cpp_ms'], '7.2f')} "
            f"{_fmt(r['median_ms'] / r['cpp_ms'] if r['cpp_ms'] else None, '6.2f')} "
            f"{_ratio_range(r['round_ratios']):>11s} "
            f"{_fmt(r['best_ms'] / r['cpp_best_ms'] if r['cpp_best_ms'] else None, '6.2f')} "
            f"{_fmt(r['cpp_cost'], '7.3f')} "
            f"{_fmt(r['cpp_expansions'], '6d')} {r['wall_ms']:7.2f} "
            f"{_fmt(r['wall_ms'] / r['cpp_ms'] if r['cpp_ms'] else None, '6.2f')}"
        )


def _ratio_range(ratios: list[float]) -> str:
    return f"{min(ratios):.2f}-{max(ratios):.2f}" if ratios else "-"


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--cases", default="", help="comma-separated case names (default all)")
    parser.add_argument("--repeats", type=int, default=5, help="runs per case (median, best)")
    parser.add_argument(
        "--weights", default="1,1.2", help="heuristic weights to run (1 = optimal A*)"
    )
    parser.add_argument(
        "--backend",
        default="auto",
        help="comma-separated search backends: auto, python, compiled (default auto)",
    )
    parser.add_argument(
        "--quantum",
        default="on",
        help="comma-separated: on (the cases' cost quantum), off (cost_quantum = 0)",
    )
    parser.add_argument(
        "--fresh",
        default="off",
        help="comma-separated: off (repeated plans of one problem), on (a new problem per run)",
    )
    parser.add_argument(
        "--cpp",
        default="",
        help="side by side: the C++ driver built by benchmarks/cpp_sbmpo.sh (cases A-D)",
    )
    parser.add_argument(
        "--rounds",
        type=int,
        default=1,
        help="alternating rounds of --repeats plans each (with --cpp: then the C++ runs)",
    )
    parser.add_argument(
        "--pin",
        type=int,
        default=None,
        metavar="CPU",
        help="run on this CPU only, the C++ driver too (it inherits the affinity): on a "
        "machine whose CPUs differ in speed from minute to minute (this workplace's two vCPUs "
        "did, by up to 1.8x) an unpinned comparison can time the two sides on different CPUs",
    )
    args = parser.parse_args(argv)
    if args.pin is not None:
        if not hasattr(os, "sched_setaffinity"):
            parser.error("--pin needs os.sched_setaffinity (Linux)")
        try:
            os.sched_setaffinity(0, {args.pin})
        except (OSError, ValueError, OverflowError) as exc:
            parser.error(
                f"--pin {args.pin}: {exc}; the CPUs here: {sorted(os.sched_getaffinity(0))}"
            )
    fresh_modes = [f.strip() for f in args.fresh.split(",") if f.strip()]
    if not fresh_modes or set(fresh_modes) - {"on", "off"}:
        parser.error(f"--fresh {args.fresh!r}: use on, off or on,off")
    quanta = [q.strip() for q in args.quantum.split(",") if q.strip()]
    if not quanta or set(quanta) - {"on", "off"}:
        parser.error(f"--quantum {args.quantum!r}: use on, off or on,off")
    backends = [b.strip() for b in args.backend.split(",") if b.strip()]
    weights = [float(w) for w in args.weights.split(",") if w.strip()]
    wanted = {c.strip() for c in args.cases.split(",") if c.strip()}
    cases = [c for c in CASES if not wanted or c.name in wanted or c.name.split()[0] in wanted]
    if args.rounds < 1:
        parser.error(f"--rounds {args.rounds}: must be at least 1")
    if args.cpp and not (os.path.isfile(args.cpp) and os.access(args.cpp, os.X_OK)):
        parser.error(f"--cpp {args.cpp!r} is not an executable; build it: benchmarks/cpp_sbmpo.sh")
    rows = run(cases, max(1, args.repeats), weights, backends, quanta, fresh_modes,
               cpp=args.cpp or None, rounds=args.rounds)  # fmt: skip
    print_table(rows)


if __name__ == "__main__":
    main()
