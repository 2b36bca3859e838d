"""Run wakesteer's `sim run` on the paper case for a sweep of front-turbine yaw offsets, on the
same cached box that was exported for DYNAMIKS; mean powers over t >= T_ANALYSIS.
Usage: python wakesteer_case.py SIM_BINARY BOX_CACHE OUT_CSV YAW0 [YAW0 ...]"""
import csv, subprocess, sys, tempfile, time, os

T_STOP, T_ANALYSIS = 1200, 200
sim, cache, out_csv, yaws = sys.argv[1], sys.argv[2], sys.argv[3], [float(v) for v in sys.argv[4:]]
extra = os.environ.get("SIM_ARGS", "").split()
rows = []
for yaw0 in yaws:
    with tempfile.TemporaryDirectory() as d:
        path = f"{d}/run.csv"
        t0 = time.time()
        subprocess.run([sim, "run", "--yaw", f"{yaw0},0,0", "--duration", str(T_STOP), "--cache", cache, "--out", path, *extra],
                       check=True, stdout=subprocess.DEVNULL)
        wall = time.time() - t0
        data = [r for r in csv.DictReader(open(path)) if float(r["t_s"]) >= T_ANALYSIS]
        p = [sum(float(r[f"power_kw_{i}"]) for r in data) / len(data) for i in range(3)]
    rows.append((yaw0, *p, wall))
    print(f"yaw0 {yaw0:+.0f}: power kW {[round(v, 1) for v in p]}  ({wall:.2f} s wall incl. start-up)", flush=True)
with open(out_csv, "w") as f:
    f.write("yaw0_deg,power_kw_0,power_kw_1,power_kw_2,wall_s\n")
    for r in rows:
        f.write(",".join(f"{v:.4f}" for v in r) + "\n")
