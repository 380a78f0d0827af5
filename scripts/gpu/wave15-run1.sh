#!/bin/bash
# One call (#13, sessions 22-23): head (4fd22bc: the committed specialization-constant
# pass, cb79c7d on, and the compactable closing phase), shww (4fd22bc with
# PATHREGEN_GLSL_DEFINES=BVH_SHADOW_WHILE_WHILE: any-hit rays test a node's triangles at
# once, closest-hit rays keep if-if) and mant (4fd22bc with BVH_DECODE_MANTISSA: node
# bytes to floats by the 2^23 trick). cc is head with `--compact-closing on` (the closing
# phase compacted); head runs it off, its default. bench in two alternating rounds: the
# second first, head and cc with refilling lanes (the random-ray goal on this card), then
# the first with kernel statistics and every variant; Table 1 of cc (with the
# wavefront's stage times); BDPT's Table 1 with cc.
#   at 4fd22bc: cargo build --release (plain, then with each define) -> head.gz, shww.gz,
#   mant.gz (both defines were removed after this run: docs/results/gpu/h200-wave15);
#   carry: .gl, .gpu
W=/tmp/w15a; BINS="head shww mant"
. scripts/gpu/common.sh
gpu_setup
SC=cornell-box,sibenik,sponza-dabrovic
# SHORT=1: one round of head and cc (refilling lanes), and nothing after.
ROUNDS="2 1"; [ "$SHORT" = 1 ] && ROUNDS=2
for r in $ROUNDS; do
  VS="head shww mant cc"; [ $r = 2 ] && VS="head cc"
  for v in $VS; do
    b=$v; extra=""; [ $v = cc ] && b=head && extra="--compact-closing on"
    ks="--persistent-lanes 135168"; [ $r = 1 ] && ks="--kernel-stats"
    timeout 100 $W/$b bench --shared $S --scenes $SC --time 0.5 $ks $extra --json $R/bench-$v-$r.json > $R/bench-$v-$r.md 2>&1
    echo "bench $v $r rc $?" >> $OUT/ab.txt
    grep -E "Register Count" $R/bench-$v-$r.md | sed "s/^/$v /" >> $OUT/kernel-stats.txt
  done; gpu_pack
done
[ "$SHORT" = 1 ] || for b in cc; do
  timeout 100 $W/head table1 --shared $S --scenes $SC --compact-closing on --markdown $R/table1-$b.md --json $R/table1-$b.json > $R/table1-$b.out 2>&1; echo "table1 $b rc $?" >> $OUT/ab.txt
done
gpu_pack
[ "$SHORT" = 1 ] || timeout 110 $W/head table1 --shared $S --scenes $SC --compact-closing on --integrator bdpt --markdown $R/table1-bdpt-cc.md > $R/table1-bdpt-cc.out 2>&1
echo "table1 bdpt cc rc $?" >> $OUT/ab.txt
gpu_pack
{
for r in 1 2; do for v in head shww mant cc; do grep -E "^\| (cornell|sibenik|sponza)" $R/bench-$v-$r.md 2>/dev/null | cut -d'|' -f2,6,7,8,9,10,13 | sed "s/^/$v r$r /"; done; done
for v in head; do grep -E "^\| [a-z-]+ \| random \|" $R/bench-$v-2.md | cut -c1-80 | sed "s/^/$v refill /"; done
for b in cc; do echo "== table1 $b: scene | variant | NO | PR | PR util | regen util | WF"; grep -E "^\| (cornell|sib|spo)" $R/table1-$b.md | cut -d"|" -f2,3,8,9,12,13,16; done
echo "== bdpt cc"; grep -E "^\| (cornell|sib|spo)" $R/table1-bdpt-cc.md | cut -d'|' -f2,3,7,8,9,10,13
grep -E "(head|shww|mant|cc) .*(regenerate_paths|close_paths)" $OUT/kernel-stats.txt | sed -E 's/, Binary Size [0-9]+, Stack Size 0.*//' | cut -c1-90
} > $OUT/summary.txt 2>&1
python3 -c "import json;d=json.load(open('$R/table1-cc.json'));[print(r['scene'],r['variant'],{k:round(v,2) for k,v in r['wavefront']['stage_ms'].items()}) for r in d['rows'] if r.get('wavefront')]" > $OUT/wf-stages.txt 2>&1
cut -c1-160 $OUT/summary.txt; cut -c1-200 $OUT/wf-stages.txt; grep rc $OUT/ab.txt | tr '\n' ' '
