"""Carry the values identified on measured NA DI maps into the shipped engines (issue 21 sec. 5).

The shipped engines are calibrated to data sheets; two measured maps (NREL ADVISOR FC_CI37 and FC_CI119, shipped as
``advisor_fc_ci37`` / ``advisor_fc_ci119``) identified the dimensionless combustion-law and friction values of
``studies.identify.TRANSFERABLE`` (`mobilecosim engine identify`, shipped as the engine sets
``advisor_ci37_identified`` and ``advisor_ci119_identified``). This script combines the two identifications by the
rule of ``studies.identify.combine_identified`` (the mean; the uncertainty the interval covering both 95 %
intervals), sets the combined values in each shipped engine set (its other values as shipped), re-calibrates it to its
data sheet exactly as `mobilecosim engine calibrate` does (tables every 100 r/min over the data sheet's full-load
range) and writes it as the set ``NAME_transferred``, with the carried values' sources marked "transferred from
measured NA DI maps"; then it prints the data-sheet check and the range block a sensitivity study of that engine
would use. The shipped engines themselves keep their data-sheet-only values: the transferred sets are shipped beside
them (machines ``paper_yanmar_casappa_transferred``, ``perkins_ad3152_ls45_transferred``), and docs/theory/engine.md,
"Carried into the shipped engines: measured, not adopted", says why. Re-run it when an identification changes::

    PYTHONPATH=src python3 studies/transfer_identified.py --out DIR [--from SET1,SET2] [--engines E1,E2]
    PYTHONPATH=src python3 studies/transfer_identified.py --check

``--out src/mobilecosim/params/sets/engine`` replaces the shipped ``*_transferred`` sets in a source checkout.
``--check`` computes nothing new: it exits 1, naming each difference, if the shipped ``*_transferred`` sets do not
carry the combination of the shipped identified sets (what ``tests/unit/test_engine_transfer.py`` asserts).
About 50 s per engine.
"""

import argparse
import datetime as dt
import re
import sys
from pathlib import Path

from mobilecosim.engine.calibration import calibrate, datasheet_check
from mobilecosim.engine.datasheet import load_datasheet
from mobilecosim.engine.engine import Engine
from mobilecosim.params.schema import load_set
from mobilecosim.studies import identify as ident

IDENTIFIED_SETS = ("advisor_ci37_identified", "advisor_ci119_identified")
ENGINES = ("yanmar_4tnv98", "perkins_ad3152")  # shipped engine set = its data sheet's name
TABLE_STEP_RPM = 100.0  # the shipped sets' table step (`engine calibrate` default)
CALIBRATED = ("watson_duration_deg", "cf_a_Pa", "full_load_fuel_mg_per_cycle", "mbt_soi_deg_btdc")
DESCRIPTION = (
    "{base}; with the smoke-limit loss, Chen-Flynn B and the two burn-duration exponents transferred from the two "
    "measured NA DI maps (studies/transfer_identified.py) and re-calibrated to its data sheet; not the shipped "
    "default (docs/theory/engine.md, 'Carried into the shipped engines: measured, not adopted')"
)
_DATE = re.compile(r"on \d{4}-\d{2}-\d{2}")


def transfer(engine_name: str, carried: dict, log=print):
    """The shipped engine set ``engine_name`` with the ``carried`` values (:class:`ident.Transferred`),
    re-calibrated to its data sheet; the sources of the shipped set are kept except for the carried and the
    re-calibrated values."""
    from mobilecosim.engine.calibration import calibrated_params

    old = load_set("engine", engine_name)
    ds = load_datasheet(engine_name)
    e0 = Engine(old.replace(**{k: t.value for k, t in carried.items()}))
    _, res = calibrate(e0, ds, table_step_rpm=TABLE_STEP_RPM, log=None)
    name = f"{old.name}_transferred"
    new = calibrated_params(e0.params, res, name=name)
    day = dt.date.today().isoformat()
    srcs = old.sources
    for k in CALIBRATED:  # the shipped wording, with the new date
        srcs[k] = _DATE.sub(f"on {day}", srcs[k]) if _DATE.search(srcs[k]) else new.sources[k]
    for k in ("table_speed_rpm", "target_torque_Nm"):
        if list(getattr(new, k)) != list(getattr(old, k)):
            srcs[k] = new.sources[k]
    for k, t in carried.items():
        srcs[k] = ident.transferred_source(t)
    out = type(new).from_values(
        new.model_dump(),
        sources=srcs,
        name=name,
        origin="<transfer>",
        description=DESCRIPTION.format(base=old._description),
    )
    check = datasheet_check(Engine(out), ds)
    log(
        f"{engine_name}: Watson duration {old.watson_duration_deg:g} -> {out.watson_duration_deg:g} deg, "
        f"Chen-Flynn A {old.cf_a_Pa:g} -> {out.cf_a_Pa:g} Pa; data sheet: rated power {check['rated_power_kW']:.3f} kW "
        f"({check['rated_power_dev_pct']:+.4f} %), max torque {check['max_torque_Nm']:.2f} N m at "
        f"{check['max_torque_speed_rpm']:g} r/min ({check['max_torque_dev_pct']:+.4f} %), BSFC at rated "
        f"{check['bsfc_rated_g_kWh']:.2f} g/kWh ({check['bsfc_rated_dev_pct']:+.4f} %)"
    )
    return out, check


def ranges_block(carried: dict) -> str:
    """The low/high lines of the sensitivity ranges for the carried keys."""
    return "\n".join(f"{k}: low {t.low!r}, high {t.high!r}" for k, t in carried.items())


def check_shipped(carried: dict, engines=ENGINES) -> list[str]:
    """What in the shipped ``NAME_transferred`` engine sets differs from ``carried`` (empty: nothing)."""
    bad = []
    for base in engines:
        name = f"{base}_transferred"
        p = load_set("engine", name)
        for k, t in carried.items():
            if float(getattr(p, k)) != t.value:
                bad.append(f"engine set {name}: {k} = {getattr(p, k)!r}, the combination gives {t.value!r}")
            if p.sources.get(k) != ident.transferred_source(t):
                bad.append(f"engine set {name}: the source of {k} is not the transfer's")
    return bad


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, help="folder to write the engine sets into")
    ap.add_argument("--from", dest="sets", default=",".join(IDENTIFIED_SETS), help="identified engine sets")
    ap.add_argument("--engines", default=",".join(ENGINES), help="shipped engine sets to carry the values into")
    ap.add_argument("--check", action="store_true", help="only check the shipped sets and ranges")
    a = ap.parse_args(argv)
    carried = ident.combine_identified([s.strip() for s in a.sets.split(",") if s.strip()])
    for t in carried.values():
        print(f"{t.key}: {t.value!r} ({t.low!r}..{t.high!r}) from {t.per_map}")
    engines = [e.strip() for e in a.engines.split(",") if e.strip()]
    if a.check:
        bad = check_shipped(carried, engines)
        for b in bad:
            print(b, file=sys.stderr)
        return 1 if bad else 0
    if a.out is None:
        ap.error("--out is required (or --check)")
    a.out.mkdir(parents=True, exist_ok=True)
    for name in engines:
        out, _ = transfer(name, carried)
        out.to_yaml(a.out / f"{out.name}.yaml")
        print(f"written: {a.out / (out.name + '.yaml')}")
    print("sensitivity ranges of the carried values (a range file's low/high):\n" + ranges_block(carried))
    return 0


if __name__ == "__main__":
    sys.exit(main())
