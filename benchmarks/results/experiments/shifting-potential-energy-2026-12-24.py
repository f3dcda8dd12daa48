"""(Experiment record, 2026-12-24, eighth session.)  Where particle shifting moves the settled liquid: the half-full 2D
cylinder at rest (or tilted: TILT), 2 s, dt = 0.1 l0, seed 12345; the shift's vertical mean and its potential-energy rate by
band (the wall band, the near-surface rows, the interior).  usage: python shifting-potential-energy-2026-12-24.py L0 TILT ['{overrides}']"""
import sys, os, json, numpy as np
from pathlib import Path
sys.path.insert(0, str(Path(__file__).resolve().parents[3]))
os.environ["OPENBLAS_NUM_THREADS"]="1"
from benchmarks.convergence import CYL, _cfg
from solver import Simulation, make_backend, run
spacing=float(sys.argv[1]); tilt=float(sys.argv[2]); opt=json.loads(sys.argv[3]) if len(sys.argv)>3 else {}
cfg=_cfg({**CYL,"fill":0.5},{"spacing":spacing,"dt":0.1*spacing,"t_end":2.0,"seed":12345,**opt},{"initial_tilt":tilt},False)
sim=Simulation(cfg, make_backend("numpy", quiet=True))
acc={"dz":[], "dr_out":[], "pos":[], "near":[]}
sh=sim.shifter
R=0.235
def shift(be, nb, vectors, surf_f, n_star, n0, n, l0):
    dr=sh(be, nb, vectors, surf_f, n_star, n0, n, l0)
    if sim.settled and dr is not None:
        p=sim.pos[:sim.nf]
        rad=np.sqrt(p[:,0]**2+p[:,1]**2)
        out=(dr[:,0]*p[:,0]+dr[:,1]*p[:,1])/np.maximum(rad,1e-9)
        acc["dz"].append(dr[:,1].copy()); acc["dr_out"].append(out); acc["pos"].append(p.copy()); acc["near"].append(n_star< n.f_vector_density_limit*n0)
    return dr
sim.shifter=shift
run(sim)
dz=np.concatenate(acc["dz"]); out=np.concatenate(acc["dr_out"]); pos=np.concatenate(acc["pos"]); near=np.concatenate(acc["near"])
rad=np.sqrt(pos[:,0]**2+pos[:,1]**2)
l0=spacing
m=sim.mass; g=9.81
steps=len(acc["dz"]); T=2.0
print("shifting PE power total [mW/m]: %.2f"%(1e3*m*g*dz.sum()/T))
for name,sel in [("wall band (R-r<1.5 l0)", (R-rad<1.5*l0)&~near), ("wall band 1.5-3 l0",(R-rad>=1.5*l0)&(R-rad<3*l0)&~near), ("near surface", near), ("interior", (R-rad>=3*l0)&~near)]:
    print("%-28s share of samples %.3f  mean dz %+.3e l0  mean outward %+.3e l0  PE power %+.2f mW/m"%(name, sel.mean(), dz[sel].mean()/l0, out[sel].mean()/l0, 1e3*m*g*dz[sel].sum()/T))
