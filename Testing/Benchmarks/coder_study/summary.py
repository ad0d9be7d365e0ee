#!/usr/bin/python3
# SPDX-License-Identifier: BSD-3-Clause
"""Summary of the estimates: percent vs the actual band bytes (the last encodeBand call per band)."""
import csv, os, re, sys
OUT = os.environ.get('OUT', '/tmp/coder-study/out')
seqs = ['cow', 'dance', 'horse-gallop', 'vlasic-crane']; rates = [1, 2, 4]
D = {}
for s in seqs:
    for r in rates:
        D[s, r] = {k: float(v) for k, v in csv.reader(open(f'{OUT}/est_{s}_{r}.csv'))}
        info = open(f'{OUT}/{s}_{r}.info').read()
        D[s, r]['segm'] = sum(int(m) for m in re.findall(r'^(?:SEGM|BAND) .*?\s(\d+)\s+[\d.]+$', info, re.M))
        D[s, r]['total'] = int(re.search(r'^total\s+(\d+) bytes', info, re.M).group(1))
def pct(d, k): return 100 * (d[k] / d['actual'] - 1)
mode = sys.argv[1] if len(sys.argv) > 1 else 'main'
if mode == 'check':
    print('seq rate actual_band_bytes bands(+2B each) SEGM_total diff replica_est replica%  zero_coef%  zero_groups% G8/G16/G32')
    for (s, r), d in D.items():
        zc = 100 * d['zeroCoefs'] / d['coefs_coded']
        zg = [100 * d[f'zeroGroups_G{g}'] / d[f'groups_G{g}'] for g in (8, 16, 32)]
        print(s, r, int(d['actual']), int(d['bands']), d['segm'], d['segm'] - d['actual'] - 2 * d['bands'],
              round(d['replica']), f"{pct(d,'replica'):+.3f}", f'{zc:.1f}', ' '.join(f'{z:.1f}' for z in zg))
    sys.exit()
variants = sorted(k for k in D['cow', 1] if re.match(r'^(A|AF|S15|Stab|Sideal)_G', k) or
                  (k.startswith('replica_') and not re.match(r'replica_(modes|zero|sign|g12|eg)$', k)))
rows = []
for v in variants:
    ps = [pct(D[s, r], v) for s in seqs for r in rates]
    tot = 100 * (sum(D[s, r][v] for s in seqs for r in rates) / sum(D[s, r]['actual'] for s in seqs for r in rates) - 1)
    rows.append((sum(ps) / len(ps), tot, v, ps))
rows.sort()
pat = sys.argv[2] if len(sys.argv) > 2 else ''
print('variant'.ljust(34), 'mean%  bytes%  ' + ' '.join(f'{s[:5]}{r}'.rjust(7) for s in seqs for r in rates))
for m, t, v, ps in rows:
    if re.search(pat, v):
        print(v.ljust(34), f'{m:+6.2f} {t:+6.2f} ' + ' '.join(f'{p:+7.2f}' for p in ps))
