#!/bin/bash
# One call (#13): this binary ("head") against a variant binary .gpu/binz/$V.gz built
# here, alternating in rounds on one card, on primary, diffuse and random rays; then,
# with this binary, persistent threads with dynamic ray fetch against one lane per ray
# (same process), the driver-rt peer with the diffuse set, kernel statistics of both, and
# the rt_peer test (.gpu/bin/rt_peer-test). Most important first, so a cut-short call
# still reports. Summaries land in $OUT as they come; full outputs in
# $OUT/wave3-run1.tar.gz at the end.
#   V=t36 bash scripts/gpu/wave3-run1.sh     carry: .gl, .gpu, target/release/pathregen
# Session 7 ran it at e6f9bda (36-byte triangles) with V=t48 (7446b10, 48-byte ones):
# docs/results/gpu/h100-wave3, where "t36" is the head binary.
V=${V:-t36}
for f in .gl/*.deb; do dpkg -x $f / >/dev/null 2>&1; done; ldconfig
S=$PWD/.gpu; mkdir -p /tmp/bin /tmp/w; cp target/release/pathregen /tmp/bin/head
gunzip -c $S/binz/$V.gz > /tmp/bin/$V; chmod +x /tmp/bin/$V
/tmp/bin/head devices > /dev/null 2>&1 || export VK_DRIVER_FILES=/usr/local/nvidia/share/vulkan/icd.d/nvidia_icd.json
/tmp/bin/head devices > $OUT/devices.txt 2>&1; nvidia-smi -L >> $OUT/devices.txt 2>&1; head -3 $OUT/devices.txt
SC=cornell-box,sibenik,sponza-dabrovic
ab_round() {
  for v in head $V; do
    timeout 90 /tmp/bin/$v bench --shared $S --scenes $SC --time 0.5 --spp 2 --json /tmp/w/bench-$v-$1.json > /tmp/w/bench-$v-$1.md 2>/dev/null
    grep '^| [cs]' /tmp/w/bench-$v-$1.md | cut -d'|' -f2,6,7,8,9,10 | tr -s ' ' | sed "s|^|$v $1 |" >> $OUT/ab.txt
  done
}
persistent() {
  timeout 90 /tmp/bin/head bench --shared $S --scenes $SC --time 0.3 --spp 1 --persistent-lanes $1 --json /tmp/w/persistent-$1.json > /tmp/w/persistent-$1.md 2>/dev/null
  grep -A12 "^persistent threads" /tmp/w/persistent-$1.md | grep '^| [cs]' | sed "s|^|$1 |" >> $OUT/persistent.txt
}
ab_round 1
persistent 135168
timeout 120 /tmp/bin/head bench --shared $S --scenes $SC --time 0.3 --spp 2 --peer driver-rt --json /tmp/w/peer.json > /tmp/w/peer.md 2>&1
grep -E "^\| (cornell|sib|spo)|check|driver-rt" /tmp/w/peer.md | cut -c1-260 > $OUT/peer.txt
ab_round 2
for v in head $V; do
  timeout 40 /tmp/bin/$v bench --shared $S --scenes sibenik --time 0.3 --spp 2 --kernel-stats 2>/dev/null \
    | grep -E "trace_rays|regenerate_paths" | sed "s|^|$v: |" >> $OUT/kernel-stats.txt
done
timeout 60 $S/bin/rt_peer-test > /tmp/w/rt_peer-test.txt 2>&1; echo "rt_peer test rc $?" >> /tmp/w/rt_peer-test.txt
tail -3 /tmp/w/rt_peer-test.txt >> $OUT/peer.txt
persistent 270336
persistent 67584
cd /tmp/w && tar czf $OUT/wave3-run1.tar.gz *
echo "=== kernel stats"; cut -c1-150 $OUT/kernel-stats.txt
echo "=== peer"; cat $OUT/peer.txt
echo "=== persistent (lanes | scene | set | one lane per ray | persistent | ratio | hit/miss differs | other triangle)"; cat $OUT/persistent.txt
echo "=== A/B (binary round | scene | primary | diffuse | random | NO | PR)"; cat $OUT/ab.txt
