"""Hostile inputs for the commands that read files or numbers (issue 27, "files and numbers").

:func:`make_files` writes the fixture files into a folder; :data:`CASES` lists the command
lines (``{d}`` is that folder) with what must happen:

- ``"error"``: exit status 2, one ``Error:`` line holding every needle, no traceback;
- ``"warn"``: exit status 0 and a ``warning:`` line on stderr holding every needle;
- ``"ok"``: exit status 0 (a valid input next to the hostile ones, so that a check which refuses
  everything fails).

``tests/hostile/tally_files_numbers.py`` runs them all and counts the verdicts (the report's
before/after table); ``test_hostile_files_numbers.py`` asserts them.
"""

from __future__ import annotations

import json
import shutil
import struct
import zlib
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

#: Size caps the hostile cases run under (tiny, so that "a file over the cap" is small).
SMALL_DOCUMENT_BYTES = 20_000
SMALL_TABLE_BYTES = 200_000


@dataclass(frozen=True)
class Case:
    id: str
    args: tuple[str, ...]
    expect: str = "error"
    needles: tuple[str, ...] = ()
    slow: bool = False  # runs a simulation or a fit when accepted

    def argv(self, d: Path) -> list[str]:
        return [a.replace("{d}", str(d)) for a in self.args]


def _data(name: str) -> Path:
    return Path(str(resources.files("locopower").joinpath(f"data/{name}")))


def _png_header(width: int, height: int) -> bytes:
    """A PNG whose IHDR claims ``width x height`` px and whose data is one empty IDAT."""

    def chunk(kind: bytes, body: bytes) -> bytes:
        return (
            struct.pack(">I", len(body)) + kind + body + struct.pack(">I", zlib.crc32(kind + body))
        )

    ihdr = struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)
    return (
        b"\x89PNG\r\n\x1a\n"
        + chunk(b"IHDR", ihdr)
        + chunk(b"IDAT", zlib.compress(b""))
        + (chunk(b"IEND", b""))
    )


BINARY = bytes(range(256)) * 8  # NUL bytes and everything else
#: A valid CSV header over the hardware measurement's columns.
MEASURED_HEADER = (
    "gait,d0_m,theta0_rad,omega_radps,phi_rad,mass_kg,speed_mps,power_total_w,power_basal_w"
)
MEASURED_ROW = "skating,0.08,0.15,6.28,1.5708,37.6,{speed},{power},{basal}"


def make_files(d: Path) -> Path:
    """Write every fixture file into ``d``; returns ``d``."""
    from PIL import Image

    d.mkdir(parents=True, exist_ok=True)
    for name in ("bin.csv", "bin.json", "bin.yaml", "bin.parquet", "bin.png", "bin.tsv"):
        (d / name).write_bytes(BINARY)
    (d / "latin1.csv").write_bytes(b"f_hz,turn_gain,speed_mps,turn_radius_m\n0.5,0,0.08,caf\xe9\n")
    (d / "latin1.json").write_bytes(b'{"name": "caf\xe9"}')
    for name in ("empty.csv", "empty.json", "empty.yaml", "empty.parquet", "empty.png"):
        (d / name).write_bytes(b"")
    (d / "folder.csv").mkdir(exist_ok=True)
    (d / "folder.json").mkdir(exist_ok=True)
    (d / "text.parquet").write_text("a,b\n1,2\n")
    (d / "text.png").write_text("not an image\n")
    (d / "big.json").write_text(json.dumps({"pad": "x" * (SMALL_DOCUMENT_BYTES + 10)}))
    (d / "big.csv").write_text(MEASURED_HEADER + "\n" + ("#" * 100 + "\n") * 2100)
    (d / "truncated.png").write_bytes(_png_header(40, 40)[:30])
    (d / "bomb.png").write_bytes(_png_header(30000, 30000))
    (d / "wide.png").write_bytes(_png_header(1 << 30, 1))

    # XRL logs and models
    summary = _data("xrl_synthetic_summary.csv").read_text()
    (d / "summary.csv").write_text(summary)
    lines = summary.splitlines()
    header = lines[1].split(",")
    iv, ir = header.index("speed_mps"), header.index("turn_radius_m")

    def edited(col: int, value: str, row: int = 2) -> str:
        out = list(lines)
        cells = out[row].split(",")
        cells[col] = value
        out[row] = ",".join(cells)
        return "\n".join(out) + "\n"

    for tag, value in (
        ("heavy", "fast"), ("inf", "inf"), ("nan", "nan"), ("neg", "-0.08"), ("huge", "1e9"),
        ("digits", "9" * 400), ("true", "true"),
    ):  # fmt: skip
        (d / f"summary_speed_{tag}.csv").write_text(edited(iv, value))
    (d / "summary_radius_text.csv").write_text(edited(ir, "wide"))
    (d / "summary_radius_neg.csv").write_text(edited(ir, "-3"))
    # the newcomer's slip: speeds logged in cm/s under a "speed_mps" header
    cms = [lines[0], lines[1]]
    for ln in lines[2:]:
        c = ln.split(",")
        c[iv] = repr(float(c[iv]) * 100)
        cms.append(",".join(c))
    (d / "summary_cms.csv").write_text("\n".join(cms) + "\n")

    from locopower.xrl.model import published_model

    model = published_model().to_dict()
    (d / "model.json").write_text(json.dumps(model))
    for tag, path, value in (
        ("true", ("kinematics", "speed_per_hz"), True),
        ("text", ("kinematics", "speed_per_hz"), "heavy"),
        ("digits", ("kinematics", "speed_per_hz"), 10**400),
        ("inf", ("kinematics", "speed_per_hz"), "inf"),
        ("nan", ("power", "inner", "a", "C"), "nan"),
        ("range_true", ("kinematics", "frequency_range_hz"), [True, 1.1]),
        ("range_inf", ("power", "speed_range_mps"), [0.08, "inf"]),
        ("version_text", ("format_version",), "one"),
        ("version_digits", ("format_version",), 10**400),
        ("coef_list", ("power", "outer", "a", "C"), [1, 2]),
        ("cms", ("kinematics", "speed_per_hz"), 16.08),  # fitted from a speed in cm/s
        ("leg_true", ("meta", "leg_length_m"), True),
    ):
        m = json.loads(json.dumps(model))
        node = m
        for k in path[:-1]:
            node = node[k]
        node[path[-1]] = value
        (d / f"model_{tag}.json").write_text(_dumps(m))
    (d / "model_list.json").write_text("[1, 2, 3]")
    (d / "model_deep.json").write_text("[" * 100000 + "]" * 100000)

    # simulation parameter files (--params)
    params = json.loads(_data("roller_walker_calibrated.json").read_text())["params"]
    (d / "params.json").write_text(json.dumps({"params": params}))
    for tag, key, value in (
        ("true", "rotor_inertia_kgm2", True),
        ("text", "cornering_stiffness_per_rad", "heavy"),
        ("digits", "cornering_stiffness_per_rad", 10**400),
        ("inf", "rotor_inertia_kgm2", "inf"),
        ("nan", "slip_v_min_mps", "nan"),
        ("neg", "rotor_inertia_kgm2", -1.0),
        ("tiny", "rotor_inertia_kgm2", 1e-300),
        ("eta_true", "eta_forward", True),
        ("eta_text", "eta_forward", "half"),
        ("timestep_text", "timestep_s", "fast"),
        ("law_number", "lateral_law", 3),
    ):
        (d / f"params_{tag}.json").write_text(_dumps({"params": {**params, key: value}}))
    (d / "params_list.json").write_text("[0.5]")

    # calibrate measurements
    def measured(speed="2.27", power="452.0", basal="82.0", extra="") -> str:
        return (
            MEASURED_HEADER
            + "\n"
            + MEASURED_ROW.format(speed=speed, power=power, basal=basal)
            + extra
            + "\n"
        )

    (d / "measured.csv").write_text(measured())
    for tag, kw in (
        ("speed_inf", {"speed": "inf"}), ("power_inf", {"power": "inf"}),
        ("speed_1000", {"speed": "1000"}), ("basal_neg", {"basal": "-50"}),
        ("speed_text", {"speed": "fast"}), ("power_text", {"power": "lots"}),
        ("speed_tiny", {"speed": "1e-300"}), ("power_huge", {"power": "1e12"}),
        ("speed_digits", {"speed": "9" * 400}), ("basal_nan", {"basal": "nan"}),
        ("speed_true", {"speed": "true"}), ("power_neg", {"power": "-452"}),
    ):  # fmt: skip
        (d / f"measured_{tag}.csv").write_text(measured(**kw))
    (d / "measured_mass_text.csv").write_text(measured().replace(",37.6,", ",heavy,"))
    (d / "measured_mass_zero.csv").write_text(measured().replace(",37.6,", ",0,"))
    (d / "measured_omega_inf.csv").write_text(measured().replace(",6.28,", ",inf,"))
    (d / "measured_d0_huge.csv").write_text(measured().replace("skating,0.08,", "skating,80,"))

    # mode tables, read by `plan` through a scenario
    mt_csv = _data("mode_table.csv").read_text()
    mt_json = json.loads(_data("mode_table.json").read_text())
    scenario_f = resources.files("locopower.planning.scenarios").joinpath("F.yaml").read_text()
    scenario_f = scenario_f.replace("max_expansions: 200000", "max_expansions: 2000")

    def mode_table(tag: str, csv_text: str, meta: dict | str) -> None:
        (d / f"mt_{tag}.csv").write_text(csv_text)
        side = meta if isinstance(meta, str) else _dumps(meta)
        (d / f"mt_{tag}.json").write_text(side)
        text = scenario_f.replace(
            "model: legwheel ", f"model: legwheel\n  mode_table: mt_{tag}.csv\n "
        )
        (d / f"F_{tag}.yaml").write_text(text)

    mode_table("ok", mt_csv, mt_json)
    skate = mt_csv.splitlines()[1]
    cells = skate.split(",")
    for tag, col, value in (
        ("speed_1e9", 3, "1e9"), ("speed_inf", 3, "inf"), ("speed_tiny", 3, "1e-300"),
        ("speed_text", 3, "fast"), ("power_text", 4, "lots"), ("power_neg", 4, "-5"),
        ("speed_digits", 3, "9" * 400), ("power_huge", 4, "1e30"),
    ):  # fmt: skip
        c = list(cells)
        c[col] = value
        mode_table(tag, mt_csv.replace(skate, ",".join(c)), mt_json)
    for tag, key, value in (
        ("mass_text", "mass_kg", "heavy"), ("mass_true", "mass_kg", True),
        ("mass_digits", "mass_kg", 10**400), ("mass_inf", "mass_kg", "inf"),
        ("basal_text", "basal_power_w", "some"), ("basal_neg", "basal_power_w", -82),
        ("g_text", "g_mps2", "earth"), ("g_zero", "g_mps2", 0),
        ("basal_true", "basal_power_w", True),
    ):  # fmt: skip
        mode_table(tag, mt_csv, {**mt_json, key: value})
    mode_table("side_binary", mt_csv, BINARY.decode("latin-1"))
    (d / "mt_side_binary.json").write_bytes(BINARY)
    mode_table("csv_binary", mt_csv, mt_json)
    (d / "mt_csv_binary.csv").write_bytes(BINARY)
    mode_table("side_list", mt_csv, "[1, 2]")

    # scenarios and terrain images
    (d / "scen_binary.yaml").write_bytes(BINARY)
    (d / "scen_latin1.yaml").write_bytes(b"name: caf\xe9\n")
    (d / "scen_big.yaml").write_text("# pad\n" * (SMALL_DOCUMENT_BYTES // 6 + 10))
    floor = Image.new("RGB", (16, 10), (200, 200, 200))
    floor.save(d / "floor.png")
    terrain = (
        "terrain:\n  default: vinyl\n  image:\n    file: {img}\n    metres_per_pixel: 1.0\n"
        "    legend: {{'#c8c8c8': vinyl}}\n"
    )
    base_f = (
        scenario_f[: scenario_f.index("terrain:")]
        + "{terrain}"
        + scenario_f[scenario_f.index("robot:") :]
    )
    for tag, img in (
        ("ok", "floor.png"), ("bomb", "bomb.png"), ("wide", "wide.png"), ("binary", "bin.png"),
        ("text", "text.png"), ("truncated", "truncated.png"), ("empty", "empty.png"),
        ("folder", "folder.csv"),
    ):  # fmt: skip
        (d / f"terrain_{tag}.yaml").write_text(base_f.replace("{terrain}", terrain.format(img=img)))
    occ = (
        "name: occ\nworld:\n  bounds: [0, 10, 0, 10]\n  occupancy: {{image: {img}, "
        "metres_per_pixel: 0.1}}\nrobot: {{model: unicycle}}\nstart: [1, 1, 0]\n"
        "goal: {{center: [9, 9], radius: 0.5}}\n"
    )
    for tag, img in (("bomb", "bomb.png"), ("binary", "bin.png"), ("text", "text.png")):
        (d / f"occ_{tag}.yaml").write_text(occ.format(img=img))

    # numbers in a scenario file (YAML)
    big = "9" * 400
    for tag, old_text, new_text in (
        ("expansions_digits", "max_expansions: 2000", f"max_expansions: {big}"),
        ("switch_digits", "switch_duration_s: 8.0", f"switch_duration_s: {big}"),
        ("switch_true", "switch_duration_s: 8.0", "switch_duration_s: true"),
        ("switch_text", "switch_duration_s: 8.0", "switch_duration_s: slow"),
        ("switch_nan", "switch_duration_s: 8.0", "switch_duration_s: .nan"),
        ("radius_inf", "body_radius_m: 0.35", "body_radius_m: .inf"),
        ("radius_neg", "body_radius_m: 0.35", "body_radius_m: -0.35"),
        ("charge_text", "charge_fraction: 0.13", "charge_fraction: full"),
        ("capacity_digits", "capacity_wh: 200.0", f"capacity_wh: {big}"),
        ("expansions_float", "max_expansions: 2000", "max_expansions: 2000.5"),
    ):
        assert old_text in scenario_f, old_text
        (d / f"scen_{tag}.yaml").write_text(scenario_f.replace(old_text, new_text))

    # measure logs
    from locopower.measurement.synthetic import write_synthetic_log

    write_synthetic_log(d / "log.csv")
    log = (d / "log.csv").read_text().splitlines()
    head_n = next(i for i, ln in enumerate(log) if not ln.startswith("#"))
    cols = log[head_n].split(",")

    def log_edit(tag: str, col: str, value: str, row: int = 5) -> None:
        out = list(log)
        c = out[head_n + row].split(",")
        c[cols.index(col)] = value
        out[head_n + row] = ",".join(c)
        (d / f"log_{tag}.csv").write_text("\n".join(out) + "\n")

    for tag, col, value in (
        ("voltage_text", "voltage_v", "high"), ("current_inf", "current_a", "inf"),
        ("time_text", "time_s", "noon"), ("speed_huge", "speed_mps", "1e9"),
        ("voltage_digits", "voltage_v", "9" * 400),
    ):  # fmt: skip
        if col in cols:
            log_edit(tag, col, value)
    # chart robot tables
    chart = "name,speed_m_s,specific_resistance,power_basis\nmine,1.0,0.2,electrical\n"
    (d / "robots.csv").write_text(chart)
    (d / "robots_text.csv").write_text(chart.replace("0.2", "low"))
    (d / "robots_inf.csv").write_text(chart.replace("1.0", "inf"))
    (d / "robots_true.csv").write_text(chart.replace("0.2", "true"))
    (d / "robots_digits.csv").write_text(chart.replace("0.2", "9" * 400))
    # sweep output folder with a binary results table
    (d / "sweep_bin").mkdir(exist_ok=True)
    (d / "sweep_bin" / "results.csv").write_bytes(BINARY)
    (d / "sweep_latin").mkdir(exist_ok=True)
    (d / "sweep_latin" / "results.csv").write_bytes(b"d0_m,eps\n0.05,caf\xe9\n")
    shutil.copy(_data("xrl_synthetic_trials.parquet"), d / "trials.parquet")
    shutil.copy(_data("xrl_synthetic_samples.parquet"), d / "samples.parquet")
    return d


def _dumps(obj) -> str:
    """JSON text that keeps Python ints of any size (json.dumps does) and bools as true/false."""
    return json.dumps(obj)


def _c(id_: str, *args: str, expect: str = "error", needles: tuple[str, ...] = (), slow=False):
    return Case(id_, tuple(args), expect, needles, slow)


def _file_cases() -> list[Case]:
    out: list[Case] = []
    # every file input x the usual wrong files
    inputs = {
        "fit-summary": (["fit", "--summary"], "csv", []),
        "fit-trials": (
            ["fit", "--samples", "{d}/samples.parquet", "--resistance-ohm", "0.3", "--trials"],
            "parquet",
            [],
        ),
        "power-model": (
            ["power", "--speed-mps", "0.1", "--turn-radius-m", "2", "--model"],
            "json",
            [],
        ),
        "plan-model": (["plan", "E", "--model"], "json", []),
        "simulate-params": (["simulate", "--params"], "json", []),
        "sweep-params": (
            ["sweep", "--d0-m", "0.05", "--no-plots", "--out", "{d}/sw", "--params"],
            "json",
            [],
        ),
        "calibrate": (["calibrate", "--max-evals", "3", "--out", "{d}/cal.json"], "csv", []),
        "plan-scenario": (["plan"], "yaml", []),
        "measure": (["measure", "--mass-kg", "37.6"], "csv", []),
        "chart-add": (["chart", "--out", "{d}/ch", "--add"], "csv", []),
    }
    for name, (pre, kind, _) in inputs.items():
        for bad in ("bin", "empty", "folder", "latin1", "big", "missing"):
            if bad == "folder" and kind not in ("csv", "json"):
                continue
            if bad == "latin1" and kind not in ("csv", "json"):
                continue
            if bad == "big" and kind not in ("csv", "json"):
                continue
            if bad == "empty" and kind == "yaml":
                continue
            f = f"{{d}}/{bad}.{kind}"
            needles = (f"{bad}.{kind}",) + (
                ("binary",) if bad == "bin" and kind != "parquet" else ()
            )
            out.append(_c(f"{name}-{bad}", *pre, f, needles=needles, slow=True))
    out += [
        _c(
            "fit-trials-text-parquet",
            "fit",
            "--trials",
            "{d}/text.parquet",
            "--samples",
            "{d}/samples.parquet",
            "--resistance-ohm",
            "0.3",
            needles=("text.parquet",),
        ),
        _c("fit-summary-devzero", "fit", "--summary", "/dev/zero", needles=("/dev/zero",)),
        _c("simulate-params-devzero", "simulate", "--params", "/dev/zero", needles=("/dev/zero",)),
        _c(
            "power-model-devnull",
            "power",
            "--speed-mps",
            "0.1",
            "--turn-radius-m",
            "2",
            "--model",
            "/dev/null",
            needles=("/dev/null",),
        ),
        _c("plan-scenario-binary", "plan", "{d}/scen_binary.yaml", needles=("scen_binary.yaml",)),
        _c("plan-scenario-latin1", "plan", "{d}/scen_latin1.yaml", needles=("scen_latin1.yaml",)),
        _c("plan-scenario-big", "plan", "{d}/scen_big.yaml", needles=("scen_big.yaml", "bytes")),
        _c(
            "power-model-list",
            "power",
            "--speed-mps",
            "0.1",
            "--turn-radius-m",
            "2",
            "--model",
            "{d}/model_list.json",
            needles=("model_list.json",),
        ),
        _c(
            "power-model-deep",
            "power",
            "--speed-mps",
            "0.1",
            "--turn-radius-m",
            "2",
            "--model",
            "{d}/model_deep.json",
            needles=("model_deep.json",),
        ),
        _c(
            "simulate-params-list",
            "simulate",
            "--params",
            "{d}/params_list.json",
            needles=("params_list.json",),
        ),
        _c(
            "sweep-results-binary",
            "sweep",
            "--d0-m",
            "0.05",
            "--no-plots",
            "--out",
            "{d}/sweep_bin",
            needles=("results.csv", "binary"),
            slow=True,
        ),
        _c(
            "sweep-results-latin1",
            "sweep",
            "--d0-m",
            "0.05",
            "--no-plots",
            "--out",
            "{d}/sweep_latin",
            needles=("results.csv",),
            slow=True,
        ),
        _c("calibrate-binary-csv-as-tsv", "calibrate", "{d}/bin.tsv", needles=("bin.tsv",)),
    ]
    # terrain and occupancy images
    for tag, needles in (
        ("bomb", ("bomb.png", "30000 x 30000")), ("wide", ("wide.png",)),
        ("binary", ("bin.png",)), ("text", ("text.png",)), ("truncated", ("truncated.png",)),
        ("empty", ("empty.png",)), ("folder", ("folder.csv",)),
    ):  # fmt: skip
        out.append(_c(f"terrain-image-{tag}", "plan", f"{{d}}/terrain_{tag}.yaml", needles=needles))
    for tag, needles in (("bomb", ("bomb.png", "30000 x 30000")), ("binary", ("bin.png",)),
                         ("text", ("text.png",))):  # fmt: skip
        out.append(_c(f"occupancy-image-{tag}", "plan", f"{{d}}/occ_{tag}.yaml", needles=needles))
    out.append(_c("terrain-image-ok", "plan", "{d}/terrain_ok.yaml", expect="ok"))
    # mode tables
    for tag, needles in (
        ("speed_1e9", ("speed_mps='1e9'",)), ("speed_inf", ("speed_mps='inf'",)),
        ("speed_tiny", ("speed_mps='1e-300'",)), ("speed_text", ("'fast'",)),
        ("power_text", ("'lots'",)), ("power_neg", ("power_w='-5'",)),
        ("speed_digits", ("speed_mps",)), ("power_huge", ("power_w='1e30'",)),
        ("mass_text", ("mass_kg='heavy'",)), ("mass_true", ("mass_kg=true",)),
        ("mass_digits", ("mass_kg=a 401-digit integer",)), ("mass_inf", ("mass_kg",)),
        ("basal_text", ("basal_power_w='some'",)), ("basal_neg", ("basal_power_w=-82",)),
        ("g_text", ("g_mps2='earth'",)), ("g_zero", ("g_mps2=0",)),
        ("basal_true", ("basal_power_w=true",)),
        ("side_binary", ("mt_side_binary.json", "binary")),
        ("csv_binary", ("mt_csv_binary.csv", "binary")), ("side_list", ("mt_side_list.json",)),
    ):  # fmt: skip
        out.append(_c(f"mode-table-{tag}", "plan", f"{{d}}/F_{tag}.yaml", needles=needles))
    out.append(_c("mode-table-ok", "plan", "{d}/F_ok.yaml", expect="ok"))
    # model files
    for tag, needles in (
        ("true", ("speed_per_hz=true",)), ("text", ("speed_per_hz='heavy'",)),
        ("digits", ("speed_per_hz=a 401-digit integer",)), ("inf", ("speed_per_hz",)),
        ("nan", ("nan",)), ("range_true", ("true",)), ("range_inf", ("inf",)),
        ("version_text", ("format_version='one'",)),
        ("version_digits", ("format_version=a 401-digit integer",)),
        ("coef_list", ("C",)), ("cms", ("stride per gait cycle", "leg lengths")),
        ("leg_true", ("leg_length_m=true",)),
    ):  # fmt: skip
        out.append(
            _c(
                f"model-{tag}",
                "power",
                "--speed-mps",
                "0.1",
                "--turn-radius-m",
                "2",
                "--model",
                f"{{d}}/model_{tag}.json",
                needles=needles,
            )
        )
        out.append(
            _c(
                f"plan-model-{tag}",
                "plan",
                "E",
                "--model",
                f"{{d}}/model_{tag}.json",
                needles=needles,
            )
        )
    out.append(
        _c(
            "power-model-ok",
            "power",
            "--speed-mps",
            "0.1",
            "--turn-radius-m",
            "2",
            "--model",
            "{d}/model.json",
            expect="ok",
        )
    )
    # --params values
    for tag, needles in (
        ("true", ("rotor_inertia_kgm2=true",)), ("text", ("cornering_stiffness_per_rad='heavy'",)),
        ("digits", ("cornering_stiffness_per_rad=a 401-digit integer",)),
        ("inf", ("rotor_inertia_kgm2",)), ("nan", ("slip_v_min_mps",)),
        ("neg", ("rotor_inertia_kgm2=-1",)), ("tiny", ("rotor_inertia_kgm2=1e-300",)),
        ("eta_true", ("eta_forward=true",)), ("eta_text", ("eta_forward='half'",)),
        ("timestep_text", ("timestep_s='fast'",)), ("law_number", ("lateral_law=3",)),
    ):  # fmt: skip
        out.append(
            _c(
                f"params-{tag}",
                "simulate",
                "--params",
                f"{{d}}/params_{tag}.json",
                "--duration-s",
                "4",
                needles=needles,
                slow=True,
            )
        )
    # calibrate rows
    for tag, needles in (
        ("speed_inf", ("speed_mps=inf",)), ("power_inf", ("power_total_w=inf",)),
        ("speed_1000", ("speed_mps=1000",)), ("basal_neg", ("power_basal_w=-50",)),
        ("speed_text", ("speed_mps='fast'",)), ("power_text", ("power_total_w='lots'",)),
        ("speed_tiny", ("speed_mps=1e-300",)), ("power_huge", ("power_total_w=1e+12",)),
        ("speed_digits", ("speed_mps",)), ("basal_nan", ("power_basal_w",)),
        ("speed_true", ("speed_mps=",)), ("power_neg", ("power_total_w=-452",)),
        ("mass_text", ("mass_kg='heavy'",)), ("mass_zero", ("mass_kg=0",)),
        ("omega_inf", ("omega_radps=inf",)), ("d0_huge", ("d0_m=80",)),
    ):  # fmt: skip
        out.append(
            _c(
                f"calibrate-{tag}",
                "calibrate",
                f"{{d}}/measured_{tag}.csv",
                "--max-evals",
                "3",
                "--out",
                "{d}/cal.json",
                needles=needles,
                slow=True,
            )
        )
    # fit summary cells
    for tag, needles in (
        ("heavy", ("speed_mps", "'fast'")), ("inf", ("speed_mps", "inf")),
        ("nan", ("speed_mps",)), ("neg", ("speed_mps", "-0.08")), ("huge", ("speed_mps",)),
        ("digits", ("speed_mps",)), ("true", ("speed_mps",)),
    ):  # fmt: skip
        out.append(
            _c(
                f"fit-speed-{tag}",
                "fit",
                "--summary",
                f"{{d}}/summary_speed_{tag}.csv",
                needles=needles,
                slow=True,
            )
        )
    out += [
        _c(
            "fit-radius-text",
            "fit",
            "--summary",
            "{d}/summary_radius_text.csv",
            needles=("turn_radius_m", "'wide'"),
            slow=True,
        ),
        _c(
            "fit-radius-neg",
            "fit",
            "--summary",
            "{d}/summary_radius_neg.csv",
            needles=("turn_radius_m",),
            slow=True,
        ),
        _c("fit-summary-ok", "fit", "--summary", "{d}/summary.csv", expect="ok", slow=True),
    ]
    # numbers in a scenario file
    for tag, needles in (
        ("expansions_digits", ("max_expansions", "400-digit")),
        ("switch_digits", ("switch_duration_s", "400-digit")),
        ("switch_true", ("switch_duration_s",)), ("switch_text", ("switch_duration_s",)),
        ("switch_nan", ("switch_duration_s",)), ("radius_inf", ("body_radius_m",)),
        ("radius_neg", ("body_radius_m",)), ("charge_text", ("charge_fraction",)),
        ("capacity_digits", ("capacity_wh",)), ("expansions_float", ("max_expansions",)),
    ):  # fmt: skip
        out.append(_c(f"scenario-{tag}", "plan", f"{{d}}/scen_{tag}.yaml", needles=needles))
    # measure log cells
    for tag, needles in (
        ("voltage_text", ("voltage", "'high'")), ("current_inf", ("current", "inf")),
        ("time_text", ("time", "'noon'")), ("speed_huge", ("speed",)),
        ("voltage_digits", ("voltage",)),
    ):  # fmt: skip
        out.append(
            _c(
                f"measure-{tag}",
                "measure",
                f"{{d}}/log_{tag}.csv",
                "--mass-kg",
                "37.6",
                needles=needles,
            )
        )
    out.append(_c("measure-ok", "measure", "{d}/log.csv", "--mass-kg", "37.6", expect="ok"))
    # chart tables
    for tag, needles in (("text", ("'low'",)), ("inf", ("inf",)), ("true", ("true",)),
                         ("digits", ("specific_resistance",))):  # fmt: skip
        out.append(
            _c(
                f"chart-{tag}",
                "chart",
                "--out",
                "{d}/ch",
                "--add",
                f"{{d}}/robots_{tag}.csv",
                needles=needles,
            )
        )
    out.append(_c("chart-ok", "chart", "--out", "{d}/ch", "--add", "{d}/robots.csv", expect="ok"))
    return out


#: (command prefix, option, bad values) for numbers typed on the command line
_OPTION_VALUES: list[tuple[tuple[str, ...], str, tuple[str, ...]]] = [
    (("power", "--turn-radius-m", "2"), "--speed-mps", ("nan", "inf", "1e400", "9" * 400, "-0.1")),
    (("power", "--speed-mps", "0.1"), "--turn-radius-m", ("nan", "-2", "0")),
    (("fit", "--summary", "{d}/summary.csv"), "--test-fraction", ("nan", "inf", "1.5")),
    (("fit", "--summary", "{d}/summary.csv"), "--mass-kg", ("nan", "inf", "0", "-8", "1e400")),
    (("fit", "--summary", "{d}/summary.csv"), "--torque-inner-min-radius-m", ("nan", "inf", "-1")),
    (
        ("fit", "--trials", "{d}/trials.parquet", "--samples", "{d}/samples.parquet"),
        "--resistance-ohm",
        ("nan", "inf", "-0.3"),
    ),
    (("simulate", "--duration-s", "4"), "--d0-m", ("nan", "inf", "1e300", "-0.05", "9" * 400)),
    (("simulate", "--duration-s", "4"), "--omega-radps", ("nan", "inf", "1e300")),
    (("simulate", "--duration-s", "4"), "--theta0-rad", ("nan", "inf")),
    (("simulate",), "--duration-s", ("nan", "inf", "-2", "1e300")),
    (("simulate", "--duration-s", "4"), "--rotor-inertia-kgm2", ("nan", "inf", "1e-300", "-1")),
    (("simulate", "--duration-s", "4"), "--cornering-stiffness-per-rad", ("nan", "inf", "1e400")),
    (("simulate", "--duration-s", "4"), "--eta-forward", ("nan", "inf", "1.5")),
    (("simulate", "--duration-s", "4"), "--timestep-s", ("nan", "inf")),
    (("mode-table", "--out", "{d}/mt"), "--basal-power-w", ("nan", "inf", "-82", "1e400")),
    (
        ("mode-table", "--out", "{d}/mt"),
        "--walk-speeds-mps",
        ("1e9", "inf", "1e-300", "nan", "0.03,inf"),
    ),
    (("measure", "{d}/log.csv"), "--mass-kg", ("nan", "inf", "0", "-37.6", "1e400", "9" * 400)),
    (("measure", "{d}/log.csv", "--mass-kg", "37.6"), "--basal-power-w", ("nan", "inf", "-82")),
    (("measure", "{d}/log.csv", "--mass-kg", "37.6"), "--basal-power-std-w", ("nan", "inf", "-1")),
    (("measure", "{d}/log.csv", "--mass-kg", "37.6"), "--tolerance", ("nan", "inf")),
    (("measure", "{d}/log.csv", "--mass-kg", "37.6"), "--rolling-s", ("nan", "inf", "-1")),
    (("plan", "E"), "--max-duration-s", ("nan", "-5", "inf")),
    (("plan", "E"), "--max-energy-j", ("nan", "-5")),
    (
        ("calibrate", "--shipped", "--max-evals", "3", "--out", "{d}/cal.json"),
        "--speed-sigma-rel",
        ("nan", "inf", "-0.02", "0"),
    ),
    (
        ("calibrate", "--shipped", "--max-evals", "3", "--out", "{d}/cal.json"),
        "--power-sigma-rel",
        ("nan", "inf", "-0.05"),
    ),
    (("sweep", "--no-plots", "--out", "{d}/swn"), "--d0-m", ("nan", "inf", "0.05,nan", "1e300")),
    (("optimize", "--max-evals", "2", "--out", "{d}/opt"), "--d0-m", ("nan:0.08", "0.03:inf")),
]


#: integers typed on the command line: (command line, option, bad values)
_INT_OPTION_VALUES: list[tuple[tuple[str, ...], str, tuple[str, ...]]] = [
    (
        ("measure", "{d}/log.csv", "--mass-kg", "37.6", "--uncertainty", "block-bootstrap"),
        "--batches",
        ("9" * 400, "2.5", "many"),
    ),
    (("sweep", "--d0-m", "0.05", "--no-plots", "--out", "{d}/swi"), "--seed", ("9" * 400, "1.5")),
    (("fit", "--summary", "{d}/summary.csv"), "--seed", ("9" * 400,)),
    (("mode-table", "--out", "{d}/mti"), "--max-skate-evals", ("9" * 400, "nan")),
    (("calibrate", "--shipped", "--out", "{d}/cal.json"), "--max-evals", ("9" * 400, "inf")),
    (("optimize", "--out", "{d}/opti"), "--max-evals", ("2.5", "9" * 400)),
]


def _option_cases() -> list[Case]:
    out = []
    for pre, opt, values in _OPTION_VALUES + _INT_OPTION_VALUES:
        for v in values:
            tag = "digits" if len(v) > 40 else v
            # the option or the quantity it sets
            needles = (f"{opt}|{opt[2:].replace('-', '_')}|{opt[2:].replace('-', ' ')[:-4]}",)
            out.append(_c(f"{pre[0]}{opt}={tag}", *pre, opt, v, needles=needles, slow=True))
    return out


def _plausibility_cases() -> list[Case]:
    return [
        # the newcomer's cm/s speed column fitted as m/s
        _c(
            "fit-speed-cm-per-s",
            "fit",
            "--summary",
            "{d}/summary_cms.csv",
            needles=("stride", "leg"),
            slow=True,
        ),
        _c(
            "measure-mass-grams",
            "measure",
            "{d}/log.csv",
            "--mass-kg",
            "37600",
            expect="warn",
            needles=("cost of transport",),
        ),
        _c(
            "measure-mass-tonnes",
            "measure",
            "{d}/log.csv",
            "--mass-kg",
            "0.0376",
            expect="warn",
            needles=("W per kg",),
        ),
    ]


CASES: list[Case] = _file_cases() + _option_cases() + _plausibility_cases()
