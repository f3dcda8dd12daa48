#!/usr/bin/env bash
# (Experiment record, 2026-12-25, fourteenth session.)  The 3D tank's free decay at l0 = 0.01 / 0.0075 / 0.005 in one
# device call: the reference section (D = 0.47 m, half full) on a quarter of the length (L = 0.235 m, TANK_LENGTH),
# so that l0 = 0.005 (about 160 k fluid particles, 16,000 steps) fits one call.  The transverse mode's linear f1 does
# not depend on L (1.19731 Hz for both lengths, analysis.linear); the end walls add their own error, which falls
# with l0 too.  Defaults, seed 12345, 8 s, decay-3d-resumable-2026-12-25.py with SAVE_CENTROID=1 (the centroid
# samples in each row, for refits over shorter windows).  The coarse two run beside the fine one.  Should the fine
# one stop at its chunk (CHUNK, default 480 s), its state comes back as $OUT/part-NN (SLIM_STATE=1).
set -u
source scripts/gpu_env.sh
nvidia-smi --query-gpu=name,driver_version --format=csv,noheader | tee -a "$OUT/env.log"
echo "commit $SWEEPMPS_COMMIT $(date -u +%FT%T)" | tee -a "$OUT/env.log"
T=$SECONDS
export F1_LINEAR=1.1973113948314467 ZETA_BOUNDARY_LAYERS=0.0008748472402784765 SLIM_STATE=1 SAVE_CENTROID=1
export TANK_LENGTH=${TANK_LENGTH:-0.235}
R=benchmarks/results/experiments/decay-3d-resumable-2026-12-25.py
timeout "${CAP:-560}" python $R "${BACKEND:-cupy}" /tmp/d3s-0.005.json 0.005 12345 "${T_END:-8}" "${CHUNK:-480}" \
  > "$OUT/d3s-0.005.log" 2>&1 &
FINE=$!
for L0 in 0.01 0.0075; do
  timeout "${CAP:-560}" python $R "${BACKEND:-cupy}" /tmp/d3s-$L0.json $L0 12345 "${T_END:-8}" 1000 > "$OUT/d3s-$L0.log" 2>&1
done
wait $FINE
cat "$OUT"/d3s-*.log | tee -a "$OUT/env.log"
[ -f /tmp/d3s-0.005.json.resume.pkl ] && split -b 15M -d /tmp/d3s-0.005.json.resume.pkl "$OUT/part-"
python - "$OUT/d3s-short-tank.json" /tmp/d3s-0.01.json /tmp/d3s-0.0075.json /tmp/d3s-0.005.json <<'PY'
import json, os, sys
rows = [json.load(open(p))["rows"][0] for p in sys.argv[2:] if os.path.exists(p)]
json.dump({"benchmark": "decay-3d", "tank_length": float(os.environ["TANK_LENGTH"]), "rows": rows}, open(sys.argv[1], "w"))
for r in rows:
    print("l0 %g: %d fluid, f1 %+.3f %%, zeta %.3f %%, %.1f ms a step" % (r["spacing"], r["n_fluid"], 100 * r["f1_error"],
                                                                         100 * r["damping_ratio"], r["ms_per_step"]))
PY
ls -la "$OUT" | tee -a "$OUT/env.log"
echo "call wall $((SECONDS - T)) s" | tee -a "$OUT/env.log"
