"""What-if behind docs/theory/engine.md, "Combustion efficiency near the smoke limit".

The engine model has a smoke-limit combustion loss, off in the shipped engines (``smoke_loss_scale_1`` = 0): the
heat released per kg of fuel is eta_c LHV with eta_c = 1 - s (1 - eta_lambda(lambda)), eta_lambda Blair's CI law
(Design and Simulation of Two-Stroke Engines, SAE R-161, 1996, pp. 303-305; ``engine.combustion``). This probe asks
what the loss would do to the engine's load characteristic if it were on: for each scale s it re-calibrates the
engine to its data sheet (``engine.calibration.calibrate``: Watson duration for MBT at the data-sheet timing,
Chen-Flynn A for the rated torque, the full-load tables), checks the data sheet, and runs the BSFC-against-load
sweep (``engine.part_load``) at 1200, 1700 and 2200 r/min. It prints, per scale, the combustion efficiency at full
load, the friction constant A the calibration needs, the BSFC minimum, its load and the rise to full load, or why
the engine cannot be calibrated.

    PYTHONPATH=src python3 studies/probe_combustion_efficiency_blair.py [ENGINE_SET] [--scales 0,0.1,0.216,0.3,0.5]
        [--plot DIR] [--json]

--plot DIR: the load-characteristic figure of every calibrated scale (``plots.engine.part_load_figure``) as
DIR/engine_bsfc_vs_load_<ENGINE_SET>_smoke_loss_<s>.png.

ENGINE_SET: a shipped engine set (default yanmar_4tnv98; perkins_ad3152 for the second machine). About 20 s per
scale. s = 0.216 puts the loss at Heywood's (1988, sect. 3.5.5) typical Diesel combustion efficiency, 98 %, at
lambda 1.4 (the upper end of the sensitivity study's range, params/sets/sensitivity/default_ranges.yaml).
"""

import json
import sys
from pathlib import Path

from mobilecosim.engine.calibration import calibrate, datasheet_check
from mobilecosim.engine.datasheet import load_datasheet
from mobilecosim.engine.engine import Engine
from mobilecosim.engine.part_load import part_load
from mobilecosim.errors import MobilecosimError
from mobilecosim.plots.engine import part_load_figure

DEFAULT_SCALES = (0.0, 0.1, 0.216, 0.3, 0.5)
SPEEDS_RPM = (1200.0, 1700.0, 2200.0)
BAR_PA = 1.0e5


def probe(name: str, scale: float, plot_dir: Path | None = None) -> dict:
    """Re-calibrate engine set ``name`` with smoke-loss scale ``scale`` [-]; its data-sheet check and part-load summary
    (and, with ``plot_dir``, its load-characteristic figure there)."""
    base = Engine.from_set(name)
    ds = load_datasheet(name)
    try:
        eng, _res = calibrate(Engine(base.params.replace(smoke_loss_scale_1=scale)), ds, log=None)
    except MobilecosimError as exc:
        return {"scale": scale, "calibrated": False, "why": str(exc)}
    check = datasheet_check(eng, ds)
    curves = part_load(eng, SPEEDS_RPM)
    if plot_dir is not None:
        part_load_figure(
            curves,
            plot_dir,
            engine_set=f"{name} re-calibrated, smoke_loss_scale_1 = {scale:g}",
            filename=f"engine_bsfc_vs_load_{name}_smoke_loss_{scale:g}.png",
        )
    out = {
        "scale": scale,
        "calibrated": True,
        "friction_constant_A_bar": eng.params.cf_a_Pa / BAR_PA,
        "watson_duration_deg": eng.params.watson_duration_deg,
        "datasheet_check": check,
        "speeds": [],
    }
    for c in curves:
        full = c.points[-1]
        out["speeds"].append(
            {
                **c.summary(),
                "lambda_full_load": full.lambda_,
                "combustion_efficiency_full_load": full.combustion_efficiency,
            }
        )
    return out


def main(argv):
    as_json = "--json" in argv
    args = [a for a in argv if a != "--json"]
    scales = DEFAULT_SCALES
    if "--scales" in args:
        i = args.index("--scales")
        scales = tuple(float(x) for x in args[i + 1].split(","))
        del args[i : i + 2]
    plot_dir = None
    if "--plot" in args:
        i = args.index("--plot")
        plot_dir = Path(args[i + 1])
        plot_dir.mkdir(parents=True, exist_ok=True)
        del args[i : i + 2]
    name = args[0] if args else "yanmar_4tnv98"
    rows = [probe(name, s, plot_dir) for s in scales]
    if as_json:
        print(json.dumps({"engine": name, "cases": rows}, indent=1, default=float))
        return
    print(f"engine {name}")
    for r in rows:
        if not r["calibrated"]:
            print(f"  s = {r['scale']:.3f}: cannot be calibrated to the data sheet: {r['why']}")
            continue
        parts = [
            f"{s['speed_rpm']:.0f} r/min: eta_c {s['combustion_efficiency_full_load']:.4f} at lambda "
            f"{s['lambda_full_load']:.3f}, min {s['min_bsfc_g_kWh']:.1f} g/kWh at {100 * s['load_at_min']:.0f} %"
            f" load, rise {s['rise_to_full_load_pct']:.2f} %"
            for s in r["speeds"]
        ]
        print(
            f"  s = {r['scale']:.3f}: A {r['friction_constant_A_bar']:.3f} bar, duration "
            f"{r['watson_duration_deg']:.1f} deg; " + "; ".join(parts)
        )
        print(f"      data sheet: {json.dumps(r['datasheet_check'], default=float)}")


if __name__ == "__main__":
    main(sys.argv[1:])
