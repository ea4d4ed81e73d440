"""Why the identification goals of issue 21 sec. 4 are missed: the figures behind docs/measured_maps.md, "Why the
identification goals are missed".

    PYTHONPATH=src python3 studies/diagnose_map_identification.py scatter      # the maps' own accuracy (no model)
    PYTHONPATH=src python3 studies/diagnose_map_identification.py residuals    # identified sets: bands, Willans lines
    PYTHONPATH=src python3 studies/diagnose_map_identification.py jacobian     # at the identified optima, 7 candidates
    PYTHONPATH=src python3 studies/diagnose_map_identification.py transfer     # cross-predictions, carried sets
    PYTHONPATH=src python3 studies/diagnose_map_identification.py transfer-shipped   # the shipped one, where it errs
    PYTHONPATH=src python3 studies/diagnose_map_identification.py continue advisor_ci119   # the fit run to its end
    PYTHONPATH=src python3 studies/diagnose_map_identification.py hold-exponents advisor_ci37  # exponents at source

``scatter``: each map's cells against a smooth surface, the fuel rate a bicubic polynomial in speed and torque (16
terms, least squares over the data cells): RMS, RMS over m - 16 degrees of freedom, leave-one-out RMS, and the
surface's rise per speed beside the cells'. ``residuals``: the shipped ``advisor_ciNN_identified`` sets against
their maps: error per cell, by load band and speed, and per speed a Willans line (fuel MEP against BMEP over the cells
up to :data:`WILLANS_MAX_LOAD`): the loss MEP where it meets zero fuel and the marginal efficiency, measured beside
model; and the model's lambda, indicated efficiency and FMEP at every cell. ``jacobian``: forward differences
(``identify.FD_STEP`` of each scale) of the map cells at the identified values, columns normalised: sensitivities,
singular values, correlations. ``transfer``: ``identify.predict`` of each map with the other map's identified values
for several carried sets. ``continue``: ``identify.identify`` started at the shipped identified values with the same
six parameters (none held, no start offset). ``hold-exponents``: ``identify.identify`` from the source values with the
burn-duration exponents held at Woschni & Anisits' 0.6 and 0.5. The last two cost a whole identification (10-40 min
on a shared core); ``transfer`` about 10 min, ``jacobian`` 2-3 min per map, ``residuals`` 1 min.
"""

import json
import sys

import numpy as np

from mobilecosim.engine import Engine
from mobilecosim.engine.measured_map import load_measured_map
from mobilecosim.machine import load_machine
from mobilecosim.params.schema import load_set
from mobilecosim.studies import identify as ident
from mobilecosim.studies.compare_map import model_at_points

MAPS = {"advisor_ci37": "advisor_fc_ci37", "advisor_ci119": "advisor_fc_ci119"}
DIRECTIONS = [("advisor_ci37", "advisor_ci119"), ("advisor_ci119", "advisor_ci37")]
LHV_J_G = 42.8e3  # fuel LHV for the marginal efficiency of a Willans line [J/g] (the engine sets' 42.8 MJ/kg)
WILLANS_MAX_LOAD = 0.75  # cells up to this share of full load: the part of the line before the smoke-limit bend
SURFACE_DEG = 3  # bicubic surface for the scatter: the lowest degree whose residual no longer falls by half


def _surface(n, t, y, deg=SURFACE_DEG):
    x = np.column_stack([(n / 3000.0) ** i * (t / 300.0) ** j for i in range(deg + 1) for j in range(deg + 1)])
    c, *_ = np.linalg.lstsq(x, y, rcond=None)
    return x, c


def scatter():
    for eng, mp in MAPS.items():
        d = ident.load_map_data(mp)
        n, t, b = d.speed_rpm, d.torque_Nm, d.bsfc_g_kWh
        p = t * n * np.pi / 30.0  # brake power [W]; fuel rate ~ b p
        for deg in (2, 3):
            x, c = _surface(n, t, b * p, deg)
            e = (x @ c) / p / b - 1.0
            m, k = len(b), x.shape[1]
            loo = []
            for i in range(m):
                keep = np.arange(m) != i
                ci, *_ = np.linalg.lstsq(x[keep], (b * p)[keep], rcond=None)
                loo.append((x[i] @ ci) / p[i] / b[i] - 1.0)
            print(
                f"{mp}: degree {deg} ({k} terms, {m} cells): RMS {100 * np.sqrt(np.mean(e**2)):.2f} %, over m - {k} "
                f"{100 * np.sqrt(np.sum(e**2) / (m - k)):.2f} %, "
                f"leave-one-out {100 * np.sqrt(np.mean(np.square(loo))):.2f} %"
            )
        x, c = _surface(n, t, b * p)
        rise_cells = [r["rise_to_top_pct"] for r in ident.per_speed_summary(d, b)]
        rise_surf = [r["rise_to_top_pct"] for r in ident.per_speed_summary(d, (x @ c) / p)]
        print(
            f"  rise per speed [%]: cells {np.round(rise_cells, 2).tolist()}, surface {np.round(rise_surf, 2).tolist()}"
        )


def _willans(t, b, vd_m3, load):
    bmep_bar = 4.0 * np.pi * t / vd_m3 / 1e5
    i = load <= WILLANS_MAX_LOAD
    slope, icpt = np.polyfit(bmep_bar[i], b[i] * bmep_bar[i], 1)  # fuel MEP ~ b bmep [g/kWh bar]
    return icpt / slope, 3.6e6 / (slope * LHV_J_G)  # loss MEP [bar], marginal efficiency [-]


def _bands(label, mm, n, t, bm, b):
    """Print the RMS, and the error by load band and its mean by speed; return (error [%], load [-], squared sum)."""
    err = 100.0 * (b / bm - 1.0)
    load = t / mm.full_load_torque_at(n * np.pi / 30.0)
    ssr = np.sum(err**2)
    means = [np.mean(err[n == s]) for s in np.unique(n)]
    print(
        f"{label}: RMS {np.sqrt(np.mean(err**2)):.2f} %, "
        f"RMS of the speeds' mean errors {np.sqrt(np.mean(np.square(means))):.2f} %"
    )
    for lo, hi in ((0.0, 0.5), (0.5, 0.8), (0.8, 1.01)):
        i = (load >= lo) & (load < hi)
        print(
            f"  load {lo:.0%}-{min(hi, 1):.0%}: {i.sum()} cells, RMS {np.sqrt(np.mean(err[i] ** 2)):.2f} %, "
            f"mean {err[i].mean():+.2f} %, share of the squared error {np.sum(err[i] ** 2) / ssr:.2f}"
        )
    return err, load, ssr


def residuals():
    for eng, mp in MAPS.items():
        mm = load_measured_map(mp)
        d = ident.load_map_data(mp)
        e = Engine(load_set("engine", f"{eng}_identified"))
        r = model_at_points(e, d.speed_rpm, d.torque_Nm)
        n, t, bm, b = d.speed_rpm, d.torque_Nm, d.bsfc_g_kWh, r["bsfc_g_kWh"]
        err, load, ssr = _bands(f"{eng}_identified on {mp}", mm, n, t, bm, b)
        for s in np.unique(n):
            i = n == s
            lm, em = _willans(t[i], bm[i], mm.displacement_m3, load[i])
            lx, ex = _willans(t[i], b[i], mm.displacement_m3, load[i])
            print(
                f"  {s:5.0f} r/min: error " + " ".join(f"{x:+.1f}" for x in err[i]) + f" % (share "
                f"{np.sum(err[i] ** 2) / ssr:.2f}); Willans loss MEP / marginal efficiency measured {lm:.2f} bar / "
                f"{em:.3f}, model {lx:.2f} / {ex:.3f}; model lambda {np.round(r['lambda_1'][i], 2).tolist()}, "
                f"eta_i {np.round(r['indicated_efficiency_1'][i], 3).tolist()}, "
                f"FMEP {np.round(r['fmep_bar'][i], 2).tolist()} bar"
            )


def jacobian():
    for eng, mp in MAPS.items():
        d = ident.load_map_data(mp)
        m = load_machine(eng)
        idp = load_set("engine", f"{eng}_identified")
        theta = {k: float(getattr(idp, k)) for k in ident.CANDIDATES}
        model = ident.MapModel(m.engine(calibrated=False).params, m.datasheet, d)
        b0 = model.bsfc(theta)
        sigma = ident.SIGMA_REL * d.bsfc_g_kWh
        keys = list(ident.CANDIDATES)
        cols = []
        for k in keys:
            h = ident.FD_STEP * ident.CANDIDATES[k]
            if theta[k] + h > ident._bounds(k)[1]:
                h = -h
            cols.append((model.bsfc({**theta, k: theta[k] + h}) - b0) / sigma / (h / ident.CANDIDATES[k]))
        j = np.column_stack(cols)
        sens = np.linalg.norm(j, axis=0)
        jn = j / sens
        corr = ident._correlation(jn)
        print(f"{eng}_identified (Chen-Flynn A {model.engine(theta).params.cf_a_Pa:.0f} Pa):")
        print("  sensitivity [sigma per scale]: " + ", ".join(f"{k} {s:.1f}" for k, s in zip(keys, sens)))
        print(f"  singular values: {np.round(np.linalg.svd(jn, compute_uv=False), 3).tolist()}")
        for k, row in zip(keys, corr):
            print(f"  corr {k:28s} {np.round(row, 2).tolist()}")
        keep = [i for i, k in enumerate(keys) if k != "cf_d_Pa_s2_m2"]
        print(f"  without D: smallest singular value {np.linalg.svd(jn[:, keep], compute_uv=False)[-1]:.3f}")


TRANSFER_SETS = {
    "TRANSFERABLE (shipped)": list(ident.TRANSFERABLE),
    "+ Woschni scale": list(ident.TRANSFERABLE) + ["woschni_scale_1"],
    "+ Chen-Flynn C": list(ident.TRANSFERABLE) + ["cf_c_Pa_s_m"],
    "+ Woschni scale and C": list(ident.TRANSFERABLE) + ["woschni_scale_1", "cf_c_Pa_s_m"],
}


def transfer(sets=None, with_datasheet_point=True):
    """Cross-predictions both ways for each carried set of ``sets`` (default :data:`TRANSFER_SETS`)."""
    for name, keys in (sets or TRANSFER_SETS).items():
        for a, b in DIRECTIONS:
            vals = ident.transferred_values(f"{a}_identified", keys=keys)
            m = load_machine(b)
            d = ident.load_map_data(MAPS[b])
            eng, bb, shape = ident.predict(m.engine(calibrated=False).params, m.datasheet, d, vals)
            rows = shape["per_speed"]
            if keys == list(ident.TRANSFERABLE):  # the shipped transfer: where its error lies
                err, _, _ = _bands(
                    f"{a} -> {b}", load_measured_map(MAPS[b]), d.speed_rpm, d.torque_Nm, d.bsfc_g_kWh, bb
                )
                for sp in np.unique(d.speed_rpm):
                    print(f"  {sp:5.0f} r/min: error " + " ".join(f"{x:+.1f}" for x in err[d.speed_rpm == sp]) + " %")
            print(
                f"{name:24s} {a} -> {b}: RMS {shape['rms_pct']:.2f} %, largest {shape['max_signed_pct']:+.1f} %, "
                f"rated BSFC {shape['rated_bsfc_deviation_pct']:+.2f} % off the data sheet, Chen-Flynn A "
                f"{eng.params.cf_a_Pa:.0f} Pa; rise within 1.5 points at "
                f"{sum(abs(r['rise_diff_points']) <= 1.5 for r in rows)} of {len(rows)} speeds"
            )
    if not with_datasheet_point:
        return
    for name, keys in (("+ Woschni, C from the sheet", TRANSFER_SETS["+ Woschni scale"]), ("C from the sheet", None)):
        for a, b in DIRECTIONS:
            c, shape = _c_for_datasheet_point(a, b, keys or list(ident.TRANSFERABLE))
            if c is None:
                print(f"{name:24s} {a} -> {b}: {shape}")
            else:
                print(f"{name:24s} {a} -> {b}: C {c:.0f} Pa s/m, RMS {shape['rms_pct']:.2f} %, data sheet met")


def _c_for_datasheet_point(a, b, keys):
    """Engine ``b`` with ``a``'s identified ``keys``, its Chen-Flynn C set by a secant (each step a calibration to
    its data sheet) so that the model meets one more data-sheet figure: the full-load BSFC at the max-torque speed,
    taken as the map's highest data cell there. Returns (C, the prediction's shape) or (None, why)."""
    vals = ident.transferred_values(f"{a}_identified", keys=keys)
    m = load_machine(b)
    base = m.engine(calibrated=False).params
    d = ident.load_map_data(MAPS[b])
    i = np.flatnonzero(np.isclose(d.speed_rpm, m.datasheet.max_torque_speed_rpm, rtol=1e-9))
    i = i[np.argmax(d.torque_Nm[i])]
    cell, target = d.subset([i]), float(d.bsfc_g_kWh[i])

    def miss(c):  # model - target [g/kWh] at that cell, or NaN where the data sheet cannot be met (A < 0)
        mm = ident.MapModel(base, m.datasheet, cell)
        th = {**vals, "cf_c_Pa_s_m": c}
        try:
            bb, _ = mm._eval(th)
        except ident._Infeasible:
            return np.nan
        return bb[0] - target if abs(mm.rated_deviation(th)) < ident.DATASHEET_SIGMA_REL else np.nan

    grid = [0.0, 750.0, 1500.0, 3000.0, 6000.0, 9000.0]  # the source 9000 and below (identified: 800-4500)
    f = [miss(c) for c in grid]
    for k in range(len(grid) - 1):
        (x0, x1), (f0, f1) = grid[k : k + 2], f[k : k + 2]
        if np.isfinite(f0) and np.isfinite(f1) and f0 * f1 <= 0.0:
            for _ in range(6):  # regula falsi inside the bracket
                xm = x0 - f0 * (x1 - x0) / (f1 - f0)
                fm = miss(xm)
                if abs(fm) < 0.05:
                    break
                if fm * f0 < 0:
                    x1, f1 = xm, fm
                else:
                    x0, f0 = xm, fm
            _, _, shape = ident.predict(base, m.datasheet, d, {**vals, "cf_c_Pa_s_m": xm})
            return xm, shape
    ok = [(c, x) for c, x in zip(grid, f) if np.isfinite(x)]
    return None, (
        f"not reachable with the data sheet met: model - {target:g} g/kWh at C = "
        + ", ".join(f"{c:.0f}: {x:+.2f}" for c, x in ok)
        + " Pa s/m; at the other C the data sheet cannot be met"
    )


def _identify(eng, keys, start, **kw):
    m = load_machine(eng)
    base = m.engine(calibrated=False).params
    res = ident.identify(
        base, m.datasheet, ident.load_map_data(MAPS[eng]), candidates=keys, fixed=start, log=print, **kw
    )
    print(
        json.dumps(
            {
                "rms_before_pct": res.rms_before_pct,
                "rms_after_pct": res.rms_after_pct,
                "values": res.values,
                "jacobian_interval": res.jacobian_interval,
                "held": res.held,
                "status": res.status,
                "evaluations": res.evaluations,
                "rated_bsfc_deviation_pct": res.rated_bsfc_deviation_pct,
            },
            indent=1,
        )
    )
    return res


def continue_fit(eng):
    """The shipped fit run on from where it stopped: start = the identified values, the same six parameters."""
    idp = load_set("engine", f"{eng}_identified")
    keys = [k for k in ident.CANDIDATES if k in idp.sources and "identified by" in idp.sources[k]]
    choose = ident.choose_identifiable

    def keep_all(j, ks):  # report the choice at this point, but keep the shipped set
        r = choose(j, ks)
        print(f"choice at the start (not applied): held {r.held}; singular values {r.singular_values}")
        r.chosen, r.held = list(ks), {}
        return r

    ident.choose_identifiable, ident.START_OFFSET = keep_all, 0.0  # this script's process only
    _identify(eng, keys, {k: float(getattr(idp, k)) for k in keys}, max_nfev=60)


def hold_exponents(eng):
    """From the source values, the burn-duration exponents held at Woschni & Anisits' (the engine sets' sources)."""
    keys = [k for k in ident.CANDIDATES if not k.startswith("watson_duration_")]
    _identify(eng, keys, None, max_nfev=40)


if __name__ == "__main__":
    cmd = sys.argv[1] if len(sys.argv) > 1 else ""
    if cmd in ("scatter", "residuals", "jacobian", "transfer"):
        globals()[cmd]()
    elif cmd == "transfer-shipped":  # the shipped transfer alone (a minute)
        transfer({"TRANSFERABLE (shipped)": list(ident.TRANSFERABLE)}, with_datasheet_point=False)
    elif cmd in ("continue", "hold-exponents") and len(sys.argv) > 2 and sys.argv[2] in MAPS:
        (continue_fit if cmd == "continue" else hold_exponents)(sys.argv[2])
    else:
        sys.exit(
            f"usage: {sys.argv[0]} scatter|residuals|jacobian|transfer|transfer-shipped"
            " | continue ENGINE | hold-exponents ENGINE"
        )
