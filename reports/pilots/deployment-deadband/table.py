"""Tabulate the deployment dead-band sweep from the eval summaries."""
import glob, os, sys, tomllib
rows = []
for d in sorted(glob.glob('/work/studies/deadband/dmax-*-band*')):
    run, band = os.path.basename(d).rsplit('-band', 1)
    for s in (1000, 1001, 1002):
        f = f'{d}/eval-box{s}/summary.toml'
        if not os.path.exists(f):
            continue
        t = tomllib.load(open(f, 'rb'))
        y = t['yaw']
        tr = [x['agents']['travel_deg_per_h'] for x in y['turbines']]
        rv = [x['agents']['reversals_per_h'] for x in y['turbines']]
        rows.append((run, float(band), s, 100 * t['power_gain'], t['rainflow']['delta_pct_mean'],
                     100 * t['rainflow']['within_limit'], max(tr), max(rv)))
import csv
with open('/work/studies/deadband/sweep.csv', 'w', newline='') as f:
    w = csv.writer(f)
    w.writerow(['run', 'yaw_deadband_deg', 'box_seed', 'power_gain_pct', 'rainflow_delta_pp',
                'rainflow_within_pct', 'max_travel_deg_per_h', 'max_reversals_per_h'])
    for r in rows:
        w.writerow([r[0], r[1], r[2], f'{r[3]:.3f}', f'{r[4]:.2f}', f'{r[5]:.1f}', f'{r[6]:.1f}', f'{r[7]:.1f}'])
print('| run | dead band | box | power gain | rainflow Delta | within | max travel | max reversals |')
print('|---|---|---|---|---|---|---|---|')
for r in rows:
    print(f"| {r[0]} | {r[1]:g} deg | {r[2]} | {r[3]:+.2f} % | {r[4]:+.1f} pp | {r[5]:.0f} % | {r[6]:.0f} deg/h | {r[7]:.0f} /h |")
