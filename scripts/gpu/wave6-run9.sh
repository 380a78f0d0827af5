#!/bin/bash
# One call (#13, session 10): study's new warm-up on the GPU. The Cornell box against its
# reference (256x256), NO and PR, budgets 0.1 to 1.6 s, with --warm-up 0 (as before) and
# with the default (0.3 s), alternating, twice; each point as seconds:spp:RMSE.
#   bash scripts/gpu/wave6-run9.sh     carry: .gl, .gpu, target/release/pathregen
for f in .gl/*.deb; do dpkg -x $f / >/dev/null 2>&1; done; ldconfig
S=$PWD/.gpu; B=$PWD/target/release/pathregen; mkdir -p /tmp/w
$B devices > /dev/null 2>&1 || export VK_DRIVER_FILES=/usr/local/nvidia/share/vulkan/icd.d/nvidia_icd.json
$B devices 2>&1 | head -1
for r in 1 2; do for w in 0 default; do
  extra=""; [ $w = 0 ] && extra="--warm-up 0"
  timeout 90 $B study $S/scenes/cornell-box/cornell-box.gltf --reference $S/reference/cornell-box/cornell-box-16k.exr --setting no --setting pr --min-time 0.1 --max-time 1.6 $extra --json /tmp/w/study-$w-$r.json > /tmp/w/study-$w-$r.out 2>&1
  python3 -c "
import json,sys
d=json.load(open('/tmp/w/study-$w-$r.json'))
for s in d['settings']:
    print('$w $r', s['name'], ' '.join('%.2fs:%dspp:%.4f' % (p['seconds'], p['spp'], p['metrics']['rmse']) for p in s['curve']))
" >> $OUT/study.txt 2>/dev/null || grep -E "^  (no|pr)" /tmp/w/study-$w-$r.out | sed "s|^|$w $r |" >> $OUT/study.txt
done; done
cd /tmp/w && tar czf $OUT/wave6-run9.tar.gz *
echo "=== (warm-up round | setting | budget:spp ...)"; cat $OUT/study.txt
