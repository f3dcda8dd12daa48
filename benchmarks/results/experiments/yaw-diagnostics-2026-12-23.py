"""Yawing-box diagnostics (tests/test_motion.py's case): the defaults against the near-surface filter; the bottom
centre's probe against the fluid's own pressure there, the mean height, the relative rotation, the repulsion's share.

usage: SPACING=0.02 yaw-diagnostics-2026-12-23.py MODE SEED T_END
MODE: def (the defaults), opt (velocity_filter = 0.05, velocity_filter_scope = near_surface), late / early (the
option from / until t = 1.5 s), vf (velocity_filter = 0.05 on every fluid pair).  The rows of MODE s0.05 in
near-surface-filter-yaw-2026-12-23.json ran this script with velocity-filters-2026-12-22.py's mode-sK patch
(its surface_filter, the previous step's n*) added to NumpyBackend.viscous_acceleration, before the option was built.
Writes /tmp/exp/yaw-MODE-SEED-SPACING-T_END.json."""
import sys, json, math, os, tempfile, numpy as np
from pathlib import Path
sys.path.insert(0, str(Path(__file__).resolve().parents[3]))   # the repository root
mode, seed, t_end = sys.argv[1], int(sys.argv[2]), float(sys.argv[3])
spacing = float(os.environ.get("SPACING", "0.02"))
OPT = {"velocity_filter": 0.05, "velocity_filter_scope": "near_surface"} if mode in ("opt", "late", "early") else ({"velocity_filter": 0.05} if mode == "vf" else {})
from solver import Simulation, make_backend, run
from solver.config import config_from_dict
G = 9.81
w, r1, h0, aa = 5.0, 0.08, 0.1, 0.1
f = os.path.join(tempfile.mkdtemp(), "yaw.csv")
with open(f, "w") as fh:
    for t in np.arange(0, t_end + 0.5, 0.05):
        fh.write(f"{round(t, 3)},0,0,0,0,0,{w * t}\n")
cfg = config_from_dict({"tank": {"shape": "box", "length": 2 * aa, "width": 2 * aa, "height": 0.2, "fill": 0.5},
                        "excitation": {"motion": "file", "motion_file": f},
                        "numerics": {"dimension": 3, "spacing": spacing, "dt": 0.05 * spacing, "t_end": t_end, "seed": seed, **OPT},
                        "output": {"interval": 0.01, "probes": [[0.0, 0.0, 0.0], [0.0, r1, 0.0], [r1, 0.0, 0.0]]}})
sim = Simulation(cfg, make_backend("numpy"))
zb = sim.scene.z_fill - sim.scene.fill_depth
NUF = sim.nu_filter
if mode == "late": sim.nu_filter = 0.0
rec = []
def sample(s, _):
    pos = np.asarray(s.pos); vel = np.asarray(s.vel); P = np.asarray(s.pressure)[:s.nf]
    r2 = pos[:, 0] ** 2 + pos[:, 1] ** 2
    surf = np.asarray(s.last["surface_fluid"]) if s.last.get("surface_fluid") is not None else None
    # surface: top particle per column bin (r2 fit over the surface set)
    row = {"t": s.t}
    if mode == "late": s.nu_filter = NUF if s.t > 1.5 else 0.0
    if mode == "early": s.nu_filter = NUF if s.t < 1.5 else 0.0
    if surf is not None and surf.dtype == bool and surf.sum() > 10:
        zs, rs = pos[surf, 2], r2[surf]
        keep = rs < 0.09 ** 2
        A = np.vstack([np.ones(keep.sum()), rs[keep]]).T
        c, k = np.linalg.lstsq(A, zs[keep], rcond=None)[0]
        row.update(zc_surf=c - zb, curv=k)
    # fluid pressure near the centre bottom: particles with r < 0.035 in the lowest layer
    low = (r2 < 0.035 ** 2) & (pos[:, 2] < zb + spacing)
    row["p_fluid_c"] = float(P[low].mean()); row["z_fluid_c"] = float(pos[low, 2].mean() - zb)
    # the surface height above the centre and near the walls: the highest particle within r < 0.03 m, and within
    # 0.03 m of the mid-point of each wall (|x| or |y| > aa - 0.03, the other coordinate within 0.03), plus l0/2
    top_c = (r2 < 0.03 ** 2)
    row["z_top_c"] = float(pos[top_c, 2].max() - zb + spacing / 2)
    mid = ((np.abs(pos[:, 0]) > aa - 0.03) & (np.abs(pos[:, 1]) < 0.03)) | ((np.abs(pos[:, 1]) > aa - 0.03) & (np.abs(pos[:, 0]) < 0.03))
    sides = [m & mid for m in (pos[:, 0] > 0, pos[:, 0] < 0, pos[:, 1] > 0, pos[:, 1] < 0)]
    row["z_top_wall"] = float(np.mean([pos[m, 2].max() for m in sides if m.any()]) - zb + spacing / 2)
    # relative angular momentum / ideal
    lz = np.mean(pos[:, 0] * vel[:, 1] - pos[:, 1] * vel[:, 0]); row["rel_rot"] = float(lz / np.mean(r2))
    row["zmean"] = float(pos[:, 2].mean() - zb)
    if s.t > 1.0 and round(s.t / 0.01) % 10 == 0:
        from benchmarks.repulsion_share import share_by_row
        sh = share_by_row(s, 1.0); row["rep_all"] = sh["all"]; row["rep_row0"] = sh["row_0"]
    rec.append(row)
s = run(sim, on_sample=sample).arrays()
t = s["time"]; pp = s["probe_pressure"]
probe_z = sim.particles.positions[np.asarray(sim.probe_index)[0]][:, -1].mean() - zb
z_c = h0 - w * w * (2 * aa * aa / 3) / (2 * G)
# the paraboloid that keeps the volume at the wall mid-points (r = aa): z_c + w^2 aa^2 / (2 g)
out = {"mode": mode, "seed": seed, "spacing": spacing, "z_c_theory": z_c, "z_wall_mid_theory": z_c + w * w * aa * aa / (2 * G),
       "probe_z": probe_z, "windows": {}}
R = {k: np.array([r.get(k, np.nan) for r in rec]) for k in set().union(*rec)}
tr = R["t"]
for lo, hi in ((1, 3), (3, 6), (6, 9), (1, t_end)):
    if hi > t_end + 1e-9: continue
    m = (t > lo) & (t <= hi); mr = (tr > lo) & (tr <= hi)
    p = pp[m].mean(axis=0)
    weight = 1000.0 * G * sim.scene.liquid_volume()
    fz, fzm = s["force"][m, 2].mean(), s["force_momentum"][m, 2].mean()
    out["windows"][f"{lo}-{hi}"] = {
        "wall_force_z_error": float(-fz / weight - 1), "momentum_force_z_error": float(-fzm / weight - 1),
        "centre_error": p[0] / (1000 * G * (z_c - probe_z)) - 1,
        "rise_y": (p[1] - p[0]) / (1000 * w * w * r1 * r1 / 2) - 1, "rise_x": (p[2] - p[0]) / (1000 * w * w * r1 * r1 / 2) - 1,
        "fluid_centre_error": float(np.mean(R["p_fluid_c"][mr] / (1000 * G * (z_c - R["z_fluid_c"][mr])))) - 1,
        "zc_surf": float(np.nanmean(R["zc_surf"][mr])), "curv_over_theory": float(np.nanmean(R["curv"][mr]) / (w * w / (2 * G))),
        "rel_rot": float(np.mean(R["rel_rot"][mr]) / w), "zmean": float(np.mean(R["zmean"][mr])),
        "rep_all": float(np.nanmean(R["rep_all"][mr])), "rep_row0": float(np.nanmean(R["rep_row0"][mr])),
        "z_top_c": float(np.mean(R["z_top_c"][mr])), "z_top_wall": float(np.mean(R["z_top_wall"][mr])),
        "p_fluid_over_column": float(np.mean(R["p_fluid_c"][mr] / (1000 * G * (R["z_top_c"][mr] - R["z_fluid_c"][mr])))) - 1}
print(json.dumps(out, indent=1, default=float))
json.dump(out, open(f"/tmp/exp/yaw-{mode}-{seed}-{spacing}-{t_end}.json", "w"), default=float, indent=1)
