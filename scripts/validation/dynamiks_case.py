"""Run DYNAMIKS (DTU's DWM solver, the reference) on the paper case, on a box that wakesteer
exported in HAWC2 format, so both solvers see the same turbulence realisation.

Usage: python dynamiks_case.py BOX_DIR OUT_CSV YAW0 [YAW0 ...]
Configuration as WindGym uses it (see shared notes): jDWMAinslieGenerator, Hill-vortex particle
motion with CutOffFrq(4), d_particle 0.2, dt 1 s, 3 x SWT-2.3-93 at 6D, 10 m/s, TI 5 %.
Writes one row per yaw: yaw0, mean power of each turbine over t >= T_ANALYSIS, CPU seconds.
"""
import sys, time
import numpy as np
from dynamiks.dwm import DWMFlowSimulation
from dynamiks.dwm.particle_deficit_profiles.ainslie import jDWMAinslieGenerator
from dynamiks.dwm.particle_motion_models import HillVortexParticleMotion, CutOffFrq
from dynamiks.sites import TurbulenceFieldSite
from dynamiks.sites.turbulence_fields import MannTurbulenceField
from dynamiks.wind_turbines import PyWakeWindTurbines
from py_wake.examples.data.lillgrund import SWT23

T_STOP, T_ANALYSIS = 1200, 200
box_dir, out_csv, yaws = sys.argv[1], sys.argv[2], [float(v) for v in sys.argv[3:]]
D = 93.0
rows = []
for yaw0 in yaws:
    files = [f"{box_dir}/{c}.bin" for c in "uvw"]
    grid = dict(Nxyz=(4096, 64, 64), dxyz=(12276 / 4096, 4, 4), L=33.6, Gamma=3.9)
    # The box is already scaled (std(u) = 0.5 m/s). Do not rescale it (scale_TI would take
    # alphaepsilon=1 at face value); instead choose alphaepsilon so that the spectrum TI the
    # wake model reads is 5 %.
    ti1 = MannTurbulenceField.from_hawc2(files, alphaepsilon=1, **grid).spectrum_TI(U=10)
    mtf = MannTurbulenceField.from_hawc2(files, alphaepsilon=(0.05 / ti1) ** 2, **grid)
    if yaw0 == yaws[0]:
        print("box std(u,v,w) [m/s]:", mtf.uvw.std(axis=(1, 2, 3)).round(4), "spectrum TI:", round(mtf.spectrum_TI(U=10), 4), flush=True)
    site = TurbulenceFieldSite(ws=10, turbulenceField=mtf)
    wts = PyWakeWindTurbines(x=[0, 6 * D, 12 * D], y=[128, 128, 128], windTurbine=SWT23())
    fs = DWMFlowSimulation(site=site, windTurbines=wts, particleDeficitGenerator=jDWMAinslieGenerator(),
                           dt=1, particleMotionModel=HillVortexParticleMotion(temporal_filter=CutOffFrq(4)),
                           d_particle=0.2)
    wts.yaw = np.array([yaw0, 0.0, 0.0])
    t0 = time.process_time()
    powers = []
    for k in range(T_STOP):
        fs.step()
        if fs.time >= T_ANALYSIS:
            powers.append(np.asarray(wts.power()).ravel() / 1000.0)
    cpu = time.process_time() - t0
    p = np.mean(powers, axis=0)
    rows.append((yaw0, *p, cpu))
    print(f"yaw0 {yaw0:+.0f}: power kW {p.round(1)}  ({cpu:.1f} CPU-s for {T_STOP} s)", flush=True)
with open(out_csv, "w") as f:
    f.write("yaw0_deg,power_kw_0,power_kw_1,power_kw_2,cpu_s\n")
    for r in rows:
        f.write(",".join(f"{v:.4f}" for v in r) + "\n")
