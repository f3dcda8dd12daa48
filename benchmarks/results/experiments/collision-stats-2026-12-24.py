# (Experiment record, 2026-12-24, sixth session: run as  python collision-stats-2026-12-24.py L0 SEED T_END OUT.json  from the
# repository root; the summary collision-stats-2026-12-24.json comes from collision-stats-summary-2026-12-24.py.)
"""Per-step statistics of the collision model in the 2D reference case (1.2 Hz, A = 15 mm): the approaching pairs
inside its reach (fluid-fluid, of them with an end flagged free surface the step before, and fluid-wall), their
mean approach per numerics.dt in l0 and distance in l0, and the normal momentum they exchange."""
import json, time
from reference_case import reference_simulation   # the case and its command line (this folder; before NumPy)
import numpy as np  # noqa: E402
sim, l0, seed, t_end, out, extra, _ = reference_simulation()
orig = sim.stabiliser
rows = []
state = {}
def stab(be, nb, vel, n, l0_):
    dv, w = orig(be, nb, vel, n, l0_)
    d = n.collision_distance * l0_
    g = nb.ff; m = g.r < d
    e = g.rij[m] / g.r[m, None]; i, j = g.i[m], g.j[m]
    vn = ((vel[j] - vel[i]) * e).sum(1); hit = vn < 0
    surf = sim.last.get("surface_fluid") if sim.last else None
    nsurf = int((surf[i[hit]] | surf[j[hit]]).sum()) if surf is not None else -1
    gb = nb.fb; mb = gb.r < d
    eb = gb.rij[mb] / gb.r[mb, None]; vnb = -(vel[gb.i[mb]] * eb).sum(1); hitb = vnb < 0
    dv2 = (dv * dv).sum(1) if dv is not None else np.zeros(1)
    state.update(n_ff=int(hit.sum()), n_ff_surf=nsurf, n_fb=int(hitb.sum()),
                 vn_ff=float(-vn[hit].mean() * n.dt / l0_) if hit.any() else 0.0,
                 r_ff=float((g.r[m][hit] / l0_).mean()) if hit.any() else 0.0,
                 dp_ff=float(np.abs(0.5 * (1 + n.restitution) * vn[hit]).sum() * sim.mass),
                 dp_fb=float(np.abs((1 + n.restitution) * vnb[hitb]).sum() * sim.mass),
                 n_moved=int((dv2 > 0).sum()))
    return dv, w
sim.stabiliser = stab
t0 = time.time()
while sim.t < t_end - 1e-9:
    r = sim.step()
    rows.append(dict(t=sim.t, fy=float(r["force"][0]), fmy=float(r["force_momentum"][0]), cg=int(r["cg_iterations"]), **state))
    if len(rows) % 2000 == 0:
        print(f"t={sim.t:.3f} wall {time.time()-t0:.0f}s", rows[-1], flush=True)
json.dump(dict(l0=l0, seed=seed, extra=extra, nf=sim.nf, mass=float(sim.mass), rows=rows), open(out, "w"))
print("done", time.time() - t0)
