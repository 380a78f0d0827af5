#!/bin/bash
# One call (#13, session 10): the traversal stack sized by a specialization constant
# (this binary, "head") against a fixed 32-entry stack (.gpu/binz/base.gz, built at
# 05200aa), two alternating rounds of bench on the three shared scenes, warm, 64 spp.
#   bash scripts/gpu/wave6-run8.sh     carry: .gl, .gpu, target/release/pathregen
for f in .gl/*.deb; do dpkg -x $f / >/dev/null 2>&1; done; ldconfig
S=$PWD/.gpu; mkdir -p /tmp/w /tmp/bin; cp $PWD/target/release/pathregen /tmp/bin/head
gunzip -c $S/binz/base.gz > /tmp/bin/base; chmod +x /tmp/bin/base
/tmp/bin/head devices > /dev/null 2>&1 || export VK_DRIVER_FILES=/usr/local/nvidia/share/vulkan/icd.d/nvidia_icd.json
/tmp/bin/head devices 2>&1 | head -1
for r in 1 2; do for v in head base; do
  timeout 120 /tmp/bin/$v bench --shared $S --scenes cornell-box,sibenik,sponza-dabrovic --time 0.1 --kernel-stats --json /tmp/w/$v-$r.json > /tmp/w/$v-$r.md 2>/tmp/w/$v-$r.err
  grep -E '^\| (cornell|sib|spo)' /tmp/w/$v-$r.md | cut -d'|' -f2,6-10 | tr -s ' ' | sed "s|^|$v $r |" >> $OUT/ab.txt
done; done
grep -h "^sibenik \(trace_rays (closest hit)\|regenerate_paths\)" /tmp/w/head-1.md /tmp/w/base-1.md | cut -d, -f1,4 > $OUT/kernel-stats.txt
cd /tmp/w && tar czf $OUT/wave6-run8.tar.gz *
echo "=== kernel stats (head, then base)"; cat $OUT/kernel-stats.txt
echo "=== A/B (binary round | scene | primary | diffuse | random | NO | PR Mrays/s)"; cat $OUT/ab.txt
