#!/usr/bin/env bash
# Before/after of the four benchmarks (issue 12): each tree runs its own benchmark scripts on its own sources,
# interleaved (tree A, B, C, A, B, C, ...) so that a change of the machine's load hits every tree alike.
#   TREES="A B C" (folders of git worktrees), ROUNDS (default 3), BENCHES (default "cosim engine hydraulics
#   steady_map"; also "cycle": the 20 s cycle on one core, run with --skip-study), CPU (default 1; steady_map uses
#   every core: its Dask cluster has one worker per core).
# Every run's JSON goes to $OUTDIR/<tree>_<bench>_<round>.json (OUTDIR default: a new temporary folder, printed) and `uptime` before each run to $OUTDIR/uptime.log;
# benchmarks/before_after.py makes the medians.
set -euo pipefail
TREES=${TREES:?set TREES to the worktree folders}
ROUNDS=${ROUNDS:-3}
BENCHES=${BENCHES:-"cosim engine hydraulics steady_map"}
CPU=${CPU:-1}
OUTDIR=${OUTDIR:-$(mktemp -d -t mobilecosim_bench.XXXXXX)}
mkdir -p "$OUTDIR"
echo "results in $OUTDIR (then: python3 benchmarks/before_after.py --dir $OUTDIR)"
for r in $(seq 1 "$ROUNDS"); do
  for b in $BENCHES; do
    for t in $TREES; do
      name=$(basename "$t")
      echo "$(date -u +%H:%M:%S) round $r $b $name: $(uptime)" | tee -a "$OUTDIR/uptime.log"
      if [ "$b" = steady_map ]; then pin=(); else pin=(taskset -c "$CPU"); fi
      # cycle: the one-core 20 s cycle figure only (the study on two workers takes minutes and needs both cores)
      if [ "$b" = cycle ]; then args=(--skip-study); else args=(); fi
      (cd "$t" && PYTHONPATH="$t/src" "${pin[@]}" python3 "benchmarks/$b.py" "${args[@]}" > "$OUTDIR/${name}_${b}_${r}.txt" 2>&1) \
        || echo "FAILED $name $b $r" | tee -a "$OUTDIR/uptime.log"
      cp "$t/benchmarks/results/$b.json" "$OUTDIR/${name}_${b}_${r}.json" 2>/dev/null || true
    done
  done
done
