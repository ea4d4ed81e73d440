#!/usr/bin/env bash
# An FMU built from the wheel works in a fresh virtual environment with only the package (and its dependencies)
# installed: build a wheel of this checkout, install it into a new venv, export FMUs with the venv's CLI and run
# them with FMPy there (no PYTHONPATH, no other environment). Prints the figures; writes
# benchmarks/results/fmi_fresh_venv.json.
#
# The check runs twice in separate processes: the first compiles the kernels into the venv's numba cache, the second
# finds them there. Each process's exit status is reported.
#
# Run:  bash benchmarks/fmi_fresh_venv.sh      (KEEP=1 keeps the venv and prints its folder)
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
WORK=$(mktemp -d -t mobilecosim_venv.XXXXXX)
[ "${KEEP:-0}" = 1 ] && echo "venv kept in $WORK" || trap 'rm -rf "$WORK"' EXIT
python3 -m pip wheel -q --no-deps -w "$WORK/wheel" "$ROOT"
WHEEL=$(ls "$WORK"/wheel/mobilecosim-*.whl)
python3 -m venv "$WORK/venv"
"$WORK/venv/bin/python" -m pip install -q "${WHEEL}[fmi]" 2>&1 | grep -v "^WARNING: Location" || true
test -x "$WORK/venv/bin/mobilecosim" || { echo "install of $WHEEL into the venv failed"; exit 1; }
cd "$WORK"
env -u PYTHONPATH "$WORK/venv/bin/mobilecosim" fmu export engine --out "$WORK/engine.fmu" --json > export_engine.json
env -u PYTHONPATH "$WORK/venv/bin/mobilecosim" fmu export governor --out "$WORK/governor.fmu" --json > export_governor.json
cat > check.py <<'PY'
import json, sys, time
from pathlib import Path

import fmpy
import mobilecosim
from fmpy import simulate_fmu
from fmpy.validation import validate_fmu

out, wheel, run, commit = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4]
work = Path.cwd()   # the temporary work folder: paths are recorded relative to it
assert Path(mobilecosim.__file__).is_relative_to(work / "venv"), mobilecosim.__file__
res = {"run": run, "commit": commit, "python": str(Path(sys.executable).relative_to(work)),
       "mobilecosim_file": str(Path(mobilecosim.__file__).relative_to(work)), "wheel": Path(wheel).name,
       "fmpy": fmpy.__version__}
for k, start in (("engine", {"rack_1": 0.6}), ("governor", {"omega_target_rad_s": 215.0, "start_rack_1": 0.4})):
    t0 = time.perf_counter()
    r = simulate_fmu(f"{k}.fmu", stop_time=0.2, step_size=0.002, output_interval=0.002, start_values=start)
    res[k] = {"validation_problems": validate_fmu(f"{k}.fmu"), "rows": len(r), "wall_s": time.perf_counter() - t0,
              "last": {n: float(r[n][-1]) for n in r.dtype.names[1:4]}}
    print(f"{k}: {len(r)} rows in {res[k]['wall_s']:.1f} s (first run compiles the kernels), last {res[k]['last']}, "
          f"validation problems: {res[k]['validation_problems'] or 'none'}")
assert res["engine"]["rows"] == 101 and res["engine"]["last"]["brake_torque_Nm"] != 0.0
print("mobilecosim from", res["mobilecosim_file"], "in the work folder")
old = json.loads(Path(out).read_text()) if run != "1" and Path(out).exists() else {}
old[f"run{run}"] = res
Path(out).write_text(json.dumps(old, indent=2))
print("written", out, flush=True)
PY
COMMIT=$(git -C "$ROOT" rev-parse --short=12 HEAD 2>/dev/null || echo unknown)
[ -n "$(git -C "$ROOT" status --porcelain --untracked-files=no 2>/dev/null)" ] && COMMIT="$COMMIT+dirty"
for RUN in 1 2; do
  set +e
  env -u PYTHONPATH "$WORK/venv/bin/python" check.py "$ROOT/benchmarks/results/fmi_fresh_venv.json" "$WHEEL" $RUN "$COMMIT"
  echo "run $RUN: exit status $?"
  set -e
done
