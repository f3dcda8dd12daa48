#!/usr/bin/env bash
# (Experiment record, 2026-12-25, twelfth session.)  Why f1 of the 3D reference cylinder hardly converges
# (+1.21 -> +1.07 % from l0 = 0.01 to 0.0075, the 2D section +0.66 -> +0.10 %, the 3D box at W = 0.2 m +1.69 ->
# +0.63 %): at l0 = 0.0075, (1) the cubic lattice's n0 as the density reference (density_reference = "lattice";
# at l0 = 0.01 it read +1.01 % against the relaxed +1.21 %), and (2) the tank shortened to L = 0.47 m with the
# defaults, which splits the end caps' share from the section's at l0 = 0.0075 (at 0.01: +1.24 / +1.34 % at
# L = 0.94 / 0.47 m).  decay-3d-2026-12-24.py, seed 12345, 8 s, both on the one GPU at once, each capped at CAP s.
# Brings back env.log and decays.tgz (d3-*.json/log).
set -u
source scripts/gpu_env.sh
nvidia-smi --query-gpu=name,driver_version --format=csv,noheader | tee -a "$OUT/env.log"
echo "commit $SWEEPMPS_COMMIT $(date -u +%FT%T)" | tee -a "$OUT/env.log"
X=benchmarks/results/experiments
export F1_LINEAR=1.1973113948314467
T=$SECONDS
ZETA_BOUNDARY_LAYERS=0.0008748472402784765 timeout "${CAP:-570}" python $X/decay-3d-2026-12-24.py cupy "$OUT/d3-lattice-0.0075.json" 0.0075 12345 8 '{"density_reference": "lattice"}' > "$OUT/d3-lattice-0.0075.log" 2>&1 &
TANK_LENGTH=0.47 ZETA_BOUNDARY_LAYERS=0.0011491079885274143 timeout "${CAP:-570}" python $X/decay-3d-2026-12-24.py cupy "$OUT/d3-L0.47-0.0075.json" 0.0075 12345 8 > "$OUT/d3-L0.47-0.0075.log" 2>&1 &
wait
echo "call wall $((SECONDS - T)) s" | tee -a "$OUT/env.log"
tail -n 3 "$OUT"/d3-*.log >> "$OUT/env.log" 2>/dev/null
(cd "$OUT" && tar czf decays.tgz d3-* 2>/dev/null && rm -f d3-*)
ls -la "$OUT"
