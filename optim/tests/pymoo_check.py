"""pymoo's side of the cross-check in pymoo.rs (run by that test, not by hand).

Reads what the Rust test wrote to the directory given as the argument, computes pymoo's figures,
and writes them to pymoo_results.txt as `key value` lines:
- eval_<f>: largest |F_pymoo - F_rust| over the points in x_<f>.csv / f_<f>.csv;
- front_<f>: IGD of the Rust front (front_<f>.csv, 1000 points) against pymoo's
  pareto_front(1000), and back_<f> the other way round (both small if the curves agree);
- igd_<f>: pymoo's IGD (pymoo.indicators.igd.IGD) of set_<f>.csv against front_<f>.csv;
- nsga2_seed<k>: final IGD on ZDT1 of pymoo's NSGA-II (its defaults: SBX eta 15 p 0.9, PM eta
  20) at the budget in budget.txt, against front_zdt1.csv.
"""

import sys
from pathlib import Path

import numpy as np
from pymoo.algorithms.moo.nsga2 import NSGA2
from pymoo.indicators.igd import IGD
from pymoo.optimize import minimize
from pymoo.problems import get_problem

out = Path(sys.argv[1])
lines = []
for f in ["zdt1", "zdt2", "zdt3", "zdt6"]:
    problem = get_problem(f)
    x = np.loadtxt(out / f"x_{f}.csv", delimiter=",", ndmin=2)
    mine = np.loadtxt(out / f"f_{f}.csv", delimiter=",", ndmin=2)
    lines.append(f"eval_{f} {np.max(np.abs(problem.evaluate(x) - mine)):.17g}")
    front = np.loadtxt(out / f"front_{f}.csv", delimiter=",", ndmin=2)
    theirs = problem.pareto_front(1000)
    lines.append(f"front_{f} {IGD(theirs).do(front):.17g}")
    lines.append(f"back_{f} {IGD(front).do(theirs):.17g}")
    obtained = np.loadtxt(out / f"set_{f}.csv", delimiter=",", ndmin=2)
    lines.append(f"igd_{f} {IGD(front).do(obtained):.17g}")

population, generations, seeds = (int(v) for v in (out / "budget.txt").read_text().split())
reference = np.loadtxt(out / "front_zdt1.csv", delimiter=",", ndmin=2)
for seed in range(1, seeds + 1):
    # n_gen counts the initial population as generation 1.
    res = minimize(get_problem("zdt1"), NSGA2(pop_size=population), ("n_gen", generations + 1),
                   seed=seed, verbose=False)
    lines.append(f"nsga2_seed{seed} {IGD(reference).do(res.F):.17g}")

(out / "pymoo_results.txt").write_text("\n".join(lines) + "\n")
