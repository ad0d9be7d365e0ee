#!/usr/bin/python3
# SPDX-License-Identifier: BSD-3-Clause
"""Table of the best variant (AF_G16_c4x4_mkp4_sctx9) at adaptation limits 1024/2048/4096, plus the
brief's variants (from est_*.csv), the replica ablations and the zero fractions."""
import csv, os
OUT = os.environ.get('OUT', '/tmp/coder-study/out')
seqs = ['cow', 'dance', 'horse-gallop', 'vlasic-crane']; rates = [1, 2, 4]
V = 'G16_c4x4_mkp4_sctx9'
def load(p): return {k: float(v) for k, v in csv.reader(open(p))}
print('seq rate actual | brief: A_G16_mk_sraw S15 Stab | best: AF1024 AF2048 AF4096 A(2^16) Sideal S15 Stab | zero coef% zgroup%G8/16/32 | replica noPrevFrame noNeigh noPrevCoord noSignCtx prevFrameOnly')
tot = {}
for s in seqs:
    for r in rates:
        e = load(f'{OUT}/est_{s}_{r}.csv')
        b = {L: load(f'{OUT}/best_{L}_{s}_{r}.csv') for L in (1024, 2048, 4096)}
        a = e['actual']
        P = lambda x: f'{100 * (x / a - 1):+6.2f}'
        cols = [e['A_G16_c4x4_mk_sraw'], e['S15_G16_c4x4_mk_sraw'], e['Stab_G16_c4x4_mk_sraw'],
                b[1024]['AF_' + V], b[2048]['AF_' + V], b[4096]['AF_' + V], e['A_' + V], e['Sideal_' + V], e['S15_' + V], e['Stab_' + V]]
        rep = [b[2048][k] for k in ('replica', 'replica_noPrevFrame', 'replica_noNeighbours', 'replica_noPrevCoord', 'replica_noSignCtx', 'replica_prevFrameOnly')]
        for i, c in enumerate(cols + rep):
            tot[i] = tot.get(i, 0) + c
        tot['a'] = tot.get('a', 0) + a
        zc = 100 * e['zeroCoefs'] / e['coefs_coded']
        zg = '/'.join(f"{100 * e[f'zeroGroups_G{g}'] / e[f'groups_G{g}']:.1f}" for g in (8, 16, 32))
        print(f'{s:12s} {r} {int(a):7d} |', ' '.join(P(c) for c in cols[:3]), '|', ' '.join(P(c) for c in cols[3:]),
              f'| {zc:5.1f} {zg} |', ' '.join(P(c) for c in rep))
a = tot['a']
print('ALL (bytes)      ', int(a), '|', ' '.join(f"{100 * (tot[i] / a - 1):+6.2f}" for i in range(16)))
# breakdown of the best variant vs the current coder's parts (all files)
parts = {}
for s in seqs:
    for r in rates:
        b = load(f'{OUT}/best_2048_{s}_{r}.csv')
        for k in ('replica_zero', 'replica_sign', 'replica_g12', 'replica_eg', 'replica_modes', 'AFclass_' + V, 'AFmag_' + V, 'AFsign_' + V, 'rawlow_' + V):
            parts[k] = parts.get(k, 0) + b[k]
print('breakdown (bytes, all files): ' + ', '.join(f'{k}={v:.0f}' for k, v in parts.items()))
