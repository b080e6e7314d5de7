"""Hostile inputs for options, cache and outcomes (issue 27): the case table.

Each :class:`Case` is a command line (plus environment) and what a correct tool does with it:

- ``refuse``: exit 2 with one ``Error:`` line holding every needle (an option that does not
  apply, a value ``simulate`` refuses, a bad file, a degenerate run);
- ``ok``: exit 0, and ``check`` (if any) finds the result physical;
- ``exit1``: ``build-kernel --check`` saying "not built" (exit 1, no traceback);
- ``failed-row``: a sweep that exits 0 with the degenerate point recorded as failed.

Used by ``test_hostile_options.py`` (in process, fast) and by ``tally.py`` (one subprocess per
case with a timeout, for the before/after verdict counts). :func:`make_files` writes the inputs
the cases read (scenario and topics files, bags, parameter files, mode tables, kernel caches).
"""

from __future__ import annotations

import json
import shutil
from dataclasses import dataclass, field
from pathlib import Path

#: Verdicts, in report order.
VERDICTS = (
    "traceback",
    "hard crash",
    "silently accepted",
    "non-physical result",
    "clean error",
    "correct",
    "wrong refusal",
    "other",
)


@dataclass(frozen=True)
class Case:
    id: str
    argv: tuple[str, ...]
    expect: str = "refuse"  # refuse | ok | exit1 | failed-row
    needles: tuple[str, ...] = ()
    env: dict[str, str] = field(default_factory=dict)
    check: str = ""  # name of a check of an "ok" result (see :func:`check_ok`)


# --- input files ---------------------------------------------------------------------------
def make_files(root: Path) -> dict[str, str]:
    """Write every input file of the cases under ``root``; returns name -> path."""
    from importlib import resources

    root.mkdir(parents=True, exist_ok=True)
    f: dict[str, str] = {}
    bad_yaml = {
        "yaml_bad1": "name: x\nworld:\n  bounds: [0, 10, 0\nstart: [0, 0, 0]\n",
        "yaml_bad2": "name: x\n  robot: : unicycle\n",
        "yaml_bad3": "name: x\nstart: [0, 0\ngoal: {center: [1, 1], radius: }}\n",
        "yaml_tab": "name: x\n\tstart: [0, 0, 0]\n",
    }
    for name, text in bad_yaml.items():
        (root / f"{name}.yaml").write_text(text)
        f[name] = str(root / f"{name}.yaml")
    # parameter files: the lateral law / gear model chosen by the file, not the command line
    for name, values in {
        "params_rigid": {"lateral_law": "rigid"},
        "params_fds": {"lateral_law": "fds"},
        "params_constant": {"gear_model": "constant"},
    }.items():
        (root / f"{name}.json").write_text(json.dumps({"params": values}))
        f[name] = str(root / f"{name}.json")
    # mode tables of scenario F with a non-finite feasible row
    data = resources.files("locopower").joinpath("data")
    table = data.joinpath("mode_table.csv").read_text().splitlines()
    meta = data.joinpath("mode_table.json").read_text()
    scen_f = resources.files("locopower.planning.scenarios").joinpath("F.yaml").read_text()
    for name, (col, value) in {
        "mt_inf_power": ("power_w", "inf"),
        "mt_neg_inf_power": ("power_w", "-inf"),
        "mt_nan_power": ("power_w", "nan"),
        "mt_inf_speed": ("speed_mps", "inf"),
    }.items():
        d = root / name
        d.mkdir(exist_ok=True)
        header = table[0].split(",")
        rows = [table[0]]
        for line in table[1:]:
            cells = line.split(",")
            if cells[0] == "vinyl" and cells[1] == "skate":
                cells[header.index(col)] = value
            rows.append(",".join(cells))
        (d / "table.csv").write_text("\n".join(rows) + "\n")
        (d / "table.json").write_text(meta)
        text = scen_f.replace("  model: legwheel", "  model: legwheel\n  mode_table: table.csv", 1)
        (d / "F.yaml").write_text(text)
        f[name] = str(d / "F.yaml")
    # measured runs for calibrate: one outside the validated skating range
    head = "gait,d0_m,theta0_rad,omega_radps,phi_rad,mass_kg,speed_mps,power_total_w,power_basal_w"
    (root / "cal_out_of_range.csv").write_text(
        head + "\nskating,0.08,0.5,6.28,1.5708,37.6,2.27,452.0,82.0\n"
    )
    f["cal_out_of_range"] = str(root / "cal_out_of_range.csv")
    # kernel caches that are not folders
    (root / "afile").write_text("not a folder\n")
    f["afile"] = str(root / "afile")
    f["out"] = str(root / "out")
    f["root"] = str(root)
    return f


def make_bags(root: Path) -> dict[str, str]:
    """A small synthetic fit bag (with its topics file) and a measurement bag (synth-logs)."""
    from locopower.cli.main import main

    root.mkdir(parents=True, exist_ok=True)
    fit_dir, meas_dir = root / "fit", root / "meas"
    if not (fit_dir / "xrl_synthetic_topics.yaml").is_file():
        small = ["--sample-rate-hz", "20", "--cycles", "2", "--seed", "5"]
        argv = ["synth-logs", "--kind", "raw", "--format", "rosbag2", "--out", str(fit_dir)]
        assert main([*argv, *small]) == 0
    if not (meas_dir / "measurement_synthetic.bag").is_file():
        argv = ["synth-logs", "--kind", "measurement", "--format", "rosbag1"]
        assert main([*argv, "--out", str(meas_dir)]) == 0
    topics = fit_dir / "xrl_synthetic_topics.yaml"
    text = topics.read_text()
    (root / "topics_bad_yaml.yaml").write_text(text.replace("legs:", "legs: [", 1))
    (root / "topics_unknown_joint.yaml").write_text(text + "  no_such_joint: 3\n")
    return {
        "fit_bag": str(fit_dir / "xrl_synthetic_raw"),
        "topics": str(topics),
        "topics_bad_yaml": str(root / "topics_bad_yaml.yaml"),
        "topics_unknown_joint": str(root / "topics_unknown_joint.yaml"),
        "meas_bag": str(meas_dir / "measurement_synthetic.bag"),
    }


# --- the cases -----------------------------------------------------------------------------
#: Every command with the simulation-physics options, with the arguments it needs to start
#: (cheap settings: a refused case never gets further).
SIM_COMMANDS = {
    "simulate": ("simulate", "--duration-s", "4"),
    "sweep": ("sweep", "--d0-m", "0.05", "--duration-s", "4", "--no-plots", "--workers", "1"),
    "optimize": ("optimize", "--d0-m", "0.04:0.06", "--duration-s", "4", "--max-evals", "9"),
    "mode-table": ("mode-table", "--quick", "--surfaces", "vinyl", "--workers", "1"),
    "calibrate": ("calibrate", "--shipped", "--max-evals", "5", "--duration-s", "4"),
    "reproduce": ("reproduce", "--fast", "--section", "scorecard"),
}
#: (given, options that do not apply to it, what the message names).
LAW_CASES = [
    (("--lateral-law", "rigid"), ("--cornering-stiffness-per-rad", "99"), "rigid lateral law"),
    (("--lateral-law", "rigid"), ("--slip-v-min-mps", "0.2"), "rigid lateral law"),
    (("--lateral-law", "rigid"), ("--fds-k-mps-per-n", "0.01"), "rigid lateral law"),
    (("--lateral-law", "fds"), ("--cornering-stiffness-per-rad", "5"), "fds lateral law"),
    (("--lateral-law", "fds"), ("--slip-v-min-mps", "0.2"), "fds lateral law"),
    (("--lateral-law", "slip-angle"), ("--fds-k-mps-per-n", "0.01"), "slip-angle lateral law"),
    ((), ("--fds-k-mps-per-n", "0.01"), "slip-angle lateral law"),
    (("--gear-model", "constant"), ("--eta-back", "0.3"), "constant gear model"),
]
SKATING_OPTS = (("--d0-m", "0.05"), ("--theta0-rad", "0.1"), ("--omega-radps", "3"),
                ("--phi-rad", "1.5"))  # fmt: skip
CRAWL_OPTS = (("--speed-mps", "0.05"), ("--lateral-reach-m", "0.3"), ("--ride-height-m", "0.2"))


def cases(f: dict[str, str]) -> list[Case]:
    """Every case, reading its input files from ``f`` (:func:`make_files`, :func:`make_bags`)."""
    out: list[Case] = []
    add = out.append
    o = f["out"]

    def so() -> str:  # the output folder of the next case
        return f"{o}/s-{len(out)}"

    def co() -> str:  # the calibrate parameter file of the next case
        return f"{o}/cal-{len(out)}.json"

    def with_out(cmd: str, *argv: str) -> tuple[str, ...]:
        n = len(out)  # a folder per case: no case sees another's results
        if cmd in ("sweep", "mode-table", "reproduce"):
            return (*argv, "--out", f"{o}/{cmd}-{n}")
        if cmd == "calibrate":
            return (*argv, "--out", f"{o}/cal-{n}.json")
        return argv

    # lateral laws and gear models, on every command that takes them
    for cmd, base in SIM_COMMANDS.items():
        for given, wrong, where in LAW_CASES:
            add(Case(f"{cmd}:{'/'.join(given) or 'default'}+{wrong[0]}",
                     with_out(cmd, *base, *given, *wrong), needles=(wrong[0], where)))  # fmt: skip
    # the law or gear model of a --params file
    for pfile, wrong, where in (
        ("params_rigid", ("--cornering-stiffness-per-rad", "9"), "rigid lateral law"),
        ("params_fds", ("--slip-v-min-mps", "0.3"), "fds lateral law"),
        ("params_constant", ("--eta-back", "0.2"), "constant gear model"),
    ):
        for cmd in ("simulate", "sweep"):
            add(Case(f"{cmd}:{pfile}+{wrong[0]}",
                     with_out(cmd, *SIM_COMMANDS[cmd], "--params", f[pfile], *wrong),
                     needles=(wrong[0], where)))  # fmt: skip
    # options that do apply are accepted (no run: --help-free check by a refused later value)
    add(Case("simulate:rigid+eta-forward ok-then-range", ("simulate", "--lateral-law", "rigid",
             "--eta-forward", "0.6", "--d0-m", "0.2"), needles=("d0_m=0.2",)))  # fmt: skip
    # gaits
    for opt in SKATING_OPTS:
        add(Case(f"simulate:crawl+{opt[0]}", ("simulate", "--gait", "crawl", *opt),
                 needles=(opt[0], "crawl gait")))  # fmt: skip
        add(Case(f"sweep:crawl+{opt[0]}", ("sweep", "--gait", "crawl", *opt, "--out", so()),
                 needles=(opt[0], "crawl gait")))  # fmt: skip
    for opt in CRAWL_OPTS:
        add(Case(f"simulate:skating+{opt[0]}", ("simulate", "--gait", "skating", *opt),
                 needles=(opt[0], "skating gait")))  # fmt: skip
        add(Case(f"sweep:skating+{opt[0]}", ("sweep", "--gait", "skating", *opt, "--out",
                 so()), needles=(opt[0], "skating gait")))  # fmt: skip
    add(Case("simulate:crawl+--from-rest", ("simulate", "--gait", "crawl", "--from-rest"),
             needles=("--from-rest", "crawl gait")))  # fmt: skip
    add(Case("sweep:study-map+--ride-height-m", ("sweep", "--study", "map", "--ride-height-m",
             "0.2", "--out", so()), needles=("--ride-height-m",)))  # fmt: skip
    # planning modes
    for cost in ("distance", "energy", "time"):
        add(Case(f"plan:pareto+cost-{cost}", ("plan", "E", "--pareto", "--cost", cost),
                 needles=(f"--cost {cost}", "--pareto")))  # fmt: skip
        add(Case(f"plan:compare+cost-{cost}", ("plan", "E", "--compare", "--cost", cost),
                 needles=(f"--cost {cost}", "--compare")))  # fmt: skip
        add(Case(f"plan:max-energy+cost-{cost}", ("plan", "E", "--max-energy-j", "500",
                 "--cost", cost), needles=(f"--cost {cost}", "--max-energy-j")))  # fmt: skip
        add(Case(f"plan:compare-modes+cost-{cost}", ("plan", "F", "--compare-modes", "--cost",
                 cost), needles=(f"--cost {cost}", "--compare-modes")))  # fmt: skip
    for tb in ("time", "energy", "none"):
        add(Case(f"plan:pareto+tie-break-{tb}", ("plan", "E", "--pareto", "--tie-break", tb),
                 needles=(f"--tie-break {tb}", "--pareto")))  # fmt: skip
        add(Case(f"plan:max-duration+tie-break-{tb}", ("plan", "E", "--max-duration-s", "60",
                 "--tie-break", tb), needles=("--tie-break", "--max-duration-s")))  # fmt: skip
    for mode in (("--pareto",), ("--compare",), ("--max-duration-s", "60"),
                 ("--max-energy-j", "500"), ("--within-battery",)):  # fmt: skip
        add(Case(f"plan:refine+{mode[0]}", ("plan", "E-recharge" if mode[0] == "--within-battery"
                 else "E", "--refine", *mode), needles=("--refine", mode[0])))  # fmt: skip
    add(Case("plan:refine+compare-modes", ("plan", "F", "--refine", "--compare-modes"),
             needles=("--refine",)))  # fmt: skip
    for scen, extra in (("A", ()), ("E", ("--compare",)), ("E", ("--pareto",))):
        add(
            Case(
                f"plan:refine-time-s-without-refine{''.join(extra)}",
                ("plan", scen, "--refine-time-s", "2", *extra),
                needles=("--refine-time-s", "--refine"),
            )
        )
    for scen, extra in (("A", ()), ("E", ("--compare",)), ("F", ("--compare-modes",))):
        add(
            Case(
                f"plan:tradeoff-time-s-without-tradeoff{''.join(extra)}",
                ("plan", scen, "--tradeoff-time-s", "5", *extra),
                needles=("--tradeoff-time-s",),
            )
        )
    add(Case("plan:pareto+no-recharge", ("plan", "E-recharge", "--pareto", "--no-recharge"),
             needles=("--no-recharge", "--pareto")))  # fmt: skip
    add(Case("plan:compare-modes+no-recharge", ("plan", "F", "--compare-modes",
             "--no-recharge"), needles=("--no-recharge",)))  # fmt: skip
    pairs = (
        (("--compare",), ("--compare-modes",)),
        (("--pareto",), ("--max-energy-j", "5")),
        (("--max-duration-s", "9"), ("--max-energy-j", "9")),
        (("--within-battery",), ("--pareto",)),
        (("--compare",), ("--pareto",)),
    )
    for a, b in pairs:
        add(Case(f"plan:{a[0]}+{b[0]}", ("plan", "E", *a, *b), needles=("exclusive",)))
    add(Case("plan:straight-on-unicycle", ("plan", "A", "--straight", "limit"),
             needles=("--straight",)))  # fmt: skip
    add(Case("plan:A ok", ("plan", "A", "--json"), "ok", check="plan_found"))
    add(Case("plan:A refine ok", ("plan", "A", "--refine", "--refine-time-s", "0.2", "--json"),
             "ok", check="plan_found"))  # fmt: skip
    # the kernel cache and LOCOPOWER_KERNEL
    for value in ("garbage", "aott", "0", "python"):
        add(Case(f"env:LOCOPOWER_KERNEL={value} plan", ("plan", "A"), needles=("LOCOPOWER_KERNEL",
                 "auto, aot, jit"), env={"LOCOPOWER_KERNEL": value}))  # fmt: skip
    add(Case("env:LOCOPOWER_KERNEL=garbage build-kernel --check", ("build-kernel", "--check"),
             needles=("LOCOPOWER_KERNEL",), env={"LOCOPOWER_KERNEL": "garbage"}))  # fmt: skip
    add(Case("env:LOCOPOWER_KERNEL=JIT plan ok", ("plan", "A", "--json"), "ok",
             env={"LOCOPOWER_KERNEL": "JIT"}, check="plan_found"))  # fmt: skip
    for where in ("afile", "afile/sub"):
        path = f"{f['root']}/{where}"
        env = {"LOCOPOWER_KERNEL_CACHE": path, "LOCOPOWER_KERNEL": "auto"}
        add(Case(f"cache:{where} build-kernel", ("build-kernel",), needles=("not a writable "
                 "folder", "LOCOPOWER_KERNEL_CACHE"), env=env))  # fmt: skip
        add(Case(f"cache:{where} build-kernel --check", ("build-kernel", "--check"), "exit1",
                 env=env))  # fmt: skip
        add(Case(f"cache:{where} plan falls back", ("plan", "A", "--json"), "ok",
                 env={**env, "LOCOPOWER_KERNEL_BUILD": "1"}, check="plan_found"))  # fmt: skip
    # degenerate simulation outcomes
    add(
        Case(
            "simulate:crawl ride-height 0.05",
            ("simulate", "--gait", "crawl", "--speed-mps", "0.06", "--ride-height-m", "0.05"),
            # refused by the robot's checks before a run (the wheel would not hang below the
            # hip): the degenerate crawl (0.2 % of its commanded speed) is never simulated
            needles=("ride_height_m = 0.05", "wheel"),
        )
    )
    add(Case("simulate:skating theta0 0 (no propulsion)", ("simulate", "--theta0-rad", "0",
             "--duration-s", "4"), needles=("did not skate", "stalled")))  # fmt: skip
    add(Case("sweep:crawl ride-height 0.05 failed row", ("sweep", "--gait", "crawl",
             "--speed-mps", "0.06", "--ride-height-m", "0.05", "--no-plots", "--workers", "1",
             "--out", f"{o}/crawl05"), needles=("ride_height_m = 0.05", "wheel")))  # fmt: skip
    add(Case("simulate:crawl ok", ("simulate", "--gait", "crawl", "--speed-mps", "0.06",
             "--json"), "ok", check="crawl_speed"))  # fmt: skip
    for name, col in (("mt_inf_power", "power_w"), ("mt_neg_inf_power", "power_w"),
                      ("mt_nan_power", "power_w"), ("mt_inf_speed", "speed_mps")):  # fmt: skip
        # the table's reader names the row and the column (fileio / numbers)
        add(Case(f"plan:mode table {name}", ("plan", f[name]), needles=(col, "row")))
        add(Case(f"plan:mode table {name} compare-modes", ("plan", f[name], "--compare-modes"),
                 needles=(col, "row")))  # fmt: skip
    # sweep checks its grid as simulate checks its run
    for opt, value in (("--lateral-reach-m", "0"), ("--lateral-reach-m", "-0.1"),
                       ("--lateral-reach-m", "nan"), ("--ride-height-m", "0"),
                       ("--ride-height-m", "-1"), ("--lateral-reach-m", "inf")):  # fmt: skip
        add(Case(f"sweep:crawl {opt} {value}", ("sweep", "--gait", "crawl", "--speed-mps", "0.06",
                 opt, value, "--no-plots", "--out", so()),
                 needles=(opt.split("-")[3],)))  # fmt: skip
        add(Case(f"simulate:crawl {opt} {value}", ("simulate", "--gait", "crawl", opt, value),
                 needles=(opt.split("-")[3],)))  # fmt: skip
    add(
        Case(
            "sweep:d0 beyond the workspace (extrapolated)",
            ("sweep", "--d0-m", "0.05,0.09", "--extrapolate", "--no-plots", "--out", so()),
            needles=("workspace",),
        )
    )
    add(
        Case(
            "sweep:theta0 beyond the yaw range",
            ("sweep", "--theta0-rad", "0.1,2", "--extrapolate", "--no-plots", "--out", so()),
            needles=("leg-yaw",),
        )
    )
    add(Case("sweep:window too short", ("sweep", "--d0-m", "0.05", "--duration-s", "1",
             "--no-plots", "--out", so()), needles=("--duration-s",)))  # fmt: skip
    # calibrate
    for n in ("0", "1", "3", "4"):
        add(Case(f"calibrate:--max-evals {n}", ("calibrate", "--shipped", "--max-evals", n,
                 "--out", co()), needles=("max_evals", ">= 5")))  # fmt: skip
    add(Case("calibrate:--max-evals 2 one parameter", ("calibrate", "--shipped", "--fit",
             "rotor_inertia_kgm2", "--max-evals", "2", "--out", co()),
             needles=(">= 3",)))  # fmt: skip
    for law_args, fit in (
        (("--lateral-law", "rigid"), "cornering_stiffness_per_rad,rotor_inertia_kgm2"),
        (("--lateral-law", "fds"), "cornering_stiffness_per_rad"),
        ((), "fds_k_mps_per_n,rotor_inertia_kgm2"),
    ):
        add(Case(f"calibrate:{'/'.join(law_args) or 'default'} --fit {fit}", ("calibrate",
                 "--shipped", *law_args, "--fit", fit, "--max-evals", "5", "--duration-s", "4",
                 "--out", co()), needles=("--fit", "lateral law")))  # fmt: skip
    add(Case("calibrate:out of range suggests its own --extrapolate", ("calibrate",
             f["cal_out_of_range"], "--out", co()), needles=("theta0_rad=0.5",
             "calibrate --extrapolate")))  # fmt: skip
    # YAML syntax errors: one line
    for name in ("yaml_bad1", "yaml_bad2", "yaml_bad3", "yaml_tab"):
        add(Case(f"plan:{name}", ("plan", f[name]), needles=("not valid YAML", "line")))
    if "fit_bag" in f:
        bag, topics, mbag = f["fit_bag"], f["topics"], f["meas_bag"]
        fit = ("fit", "--bag", bag, "--topics", topics, "--resistance-ohm", "0.3")
        meas = ("measure", "--bag", mbag, "--mass-kg", "37.6")
        add(Case("fit:topics file bad YAML", ("fit", "--bag", bag, "--topics",
                 f["topics_bad_yaml"], "--resistance-ohm", "0.3"), needles=("not valid YAML",
                 "line")))  # fmt: skip
        add(Case("fit:topics file unknown joint", ("fit", "--bag", bag, "--topics",
                 f["topics_unknown_joint"], "--resistance-ohm", "0.3"),
                 needles=("no_such_joint", "leg1_joint")))  # fmt: skip
        add(Case("fit:--leg unknown joint", (*fit, "--leg", "lf_hip=1"),
                 needles=("lf_hip", "leg1_joint")))  # fmt: skip
        for fld in ("", ":effort", ":velocity", ":position"):
            add(
                Case(
                    f"fit:motor_current=/joint_states{fld}",
                    (*fit, "--topic", f"motor_current=/joint_states{fld}"),
                    needles=("joints topic",),
                )
            )
        for key, ref in (("joints", "/joint_states:effort"), ("odometry", "/odom:twist"),
                         ("trial_marker", "/trial:data")):  # fmt: skip
            add(Case(f"fit:{key}={ref}", (*fit, "--topic", f"{key}={ref}"),
                     needles=(f"{key}={ref}", "does not apply")))  # fmt: skip
        for key, ref in (("battery", "/battery:nofield"), ("battery", "/battery:voltage"),
                         ("odometry", "/odom:pose")):  # fmt: skip
            add(Case(f"measure:{key}={ref}", (*meas, "--topic", f"{key}={ref}"),
                     needles=(f"{key}={ref}", "does not apply")))  # fmt: skip
        add(Case("measure:voltage=/battery:nofield", (*meas, "--topic", "voltage=/battery:nofield",
                 "--topic", "current=/battery:current"), needles=("/battery",)))  # fmt: skip
        add(Case("fit:bag ok", (*fit, "--json"), "ok", check="fit_ok"))
        add(Case("measure:bag ok", (*meas, "--json"), "ok", check="measure_ok"))
    return out


# --- checks of accepted results ------------------------------------------------------------
def check_ok(name: str, out: str, case: Case) -> bool:
    """Whether an accepted result is physical (``case.check``); empty name: nothing to check."""
    if not name:
        return True
    doc = json.loads(out)
    if name == "plan_found":
        return doc["status"] == "found" and doc["distance_m"] > 13.6  # > the straight line
    if name == "crawl_speed":
        m = doc["metrics"]
        return abs(m["speed_mps"] / 0.06 - 1) < 0.05 and m["eps_e"] < 50
    if name == "fit_ok":
        return bool(doc["coefficients"])
    if name == "measure_ok":
        return 0 < doc["gross_specific_resistance"] < 100 if "gross_specific_resistance" in doc \
            else True  # fmt: skip
    raise KeyError(name)


def check_failed_row(case: Case) -> bool:
    """The sweep's row of a degenerate point is failed, with its reason."""
    import pandas as pd

    out = Path(case.argv[case.argv.index("--out") + 1]) / "results.csv"
    rows = pd.read_csv(out)
    ok = bool((rows["status"] == "failed").all()) and rows["error"].str.contains("did not").all()
    shutil.rmtree(out.parent, ignore_errors=True)  # a rerun starts fresh
    return ok


def classify(case: Case, code: int | None, out: str, err: str, *, strict: bool = True) -> str:
    """The verdict of one run (``code`` None: killed by the timeout, i.e. it ran on); with
    ``strict`` a clean error must also hold the case's needles (its reason)."""
    if code is not None and code < 0:
        return "hard crash"
    if "Traceback (most recent call last)" in err:
        return "traceback"
    lines = [ln for ln in err.splitlines() if ln.strip() and not ln.startswith("locopower:")]
    clean = code == 2 and len(lines) == 1 and lines[0].startswith("Error:")
    if case.expect == "refuse":
        if clean:
            reason = all(n in lines[0] for n in case.needles)
            return "clean error" if reason or not strict else "other"
        return "silently accepted" if code in (0, None) else "other"
    if case.expect == "exit1":
        return "correct" if code == 1 else "other"
    if code is None:
        return "other"
    if clean:
        return "wrong refusal"
    if code != 0:
        return "other"
    if case.expect == "failed-row":
        return "correct" if check_failed_row(case) else "non-physical result"
    try:
        return "correct" if check_ok(case.check, out, case) else "non-physical result"
    except (ValueError, KeyError, TypeError):
        return "other"
