#!/bin/bash
# One call (#13, session 9), the first GPU run of texel reads:
# - the rt_peer test and the driver-rt peer at 48-byte triangles (their first run on a GPU);
# - an A/B on the whole bench (NO and PR included), alternating, of this binary ("head",
#   FRAME a uniform block, scene arrays as storage buffers), the same binary with the
#   scene arrays read through texel buffers ("head-texel", PATHREGEN_TEXEL_READS=1), and
#   the binaries of .gpu/binz/ named in $V: ssbo-frame (FRAME a storage buffer, built at
#   5406021) and atomic-per-lane (one atomic per regenerating lane, built at 0ca7366);
# - a small render with validation layers and texel reads;
# - Sponza's and Sibenik's rays in separate processes with the GPU's clocks beside each,
#   to see whether Sponza's 2x swing between processes follows the clocks.
# Summaries land in $OUT as they come; full outputs in $OUT/wave5-run1.tar.gz at the end.
#   V="ssbo-frame atomic-per-lane" bash scripts/gpu/wave5-run1.sh     carry: .gl, .gpu, target/release/pathregen
for f in .gl/*.deb; do dpkg -x $f / >/dev/null 2>&1; done; ldconfig
V=${V:-ssbo-frame atomic-per-lane}
S=$PWD/.gpu; mkdir -p /tmp/w /tmp/bin; B=$PWD/target/release/pathregen; cp $B /tmp/bin/head
for v in $V; do gunzip -c $S/binz/$v.gz > /tmp/bin/$v; chmod +x /tmp/bin/$v; done
$B devices > /dev/null 2>&1 || export VK_DRIVER_FILES=/usr/local/nvidia/share/vulkan/icd.d/nvidia_icd.json
$B devices > $OUT/devices.txt 2>&1; nvidia-smi -L >> $OUT/devices.txt 2>&1; head -3 $OUT/devices.txt
clocks() { nvidia-smi --query-gpu=clocks.sm,clocks.mem,temperature.gpu,power.draw,pstate --format=csv,noheader 2>&1 | head -1; }
ab_round() {
  echo "round $1 clocks: $(clocks)" >> $OUT/ab.txt
  for v in head head-texel $V; do
    e=0; [ $v = head-texel ] && e=1
    PATHREGEN_TEXEL_READS=$e timeout 100 /tmp/bin/${v%-texel} bench --shared $S --scenes cornell-box,sibenik,sponza-dabrovic --time 0.5 --spp 2 --json /tmp/w/ab-$v-$1.json > /tmp/w/ab-$v-$1.md 2>/dev/null
    grep -E '^\| (cornell|sib|spo)' /tmp/w/ab-$v-$1.md | cut -d'|' -f2,6-10 | tr -s ' ' | sed "s|^|$v $1 |" >> $OUT/ab.txt
  done
}
# The A/B first (what decides the defaults), then the rest, so that a call cut short
# still brings back the comparison.
ab_round 1
PATHREGEN_VALIDATION=1 PATHREGEN_TEXEL_READS=1 timeout 60 $B render --mode pr --width 64 --height 64 --spp 4 -o /tmp/w/val.exr > /tmp/w/validation.txt 2>&1
echo "rc $?" >> /tmp/w/validation.txt; tail -4 /tmp/w/validation.txt > $OUT/validation.txt
ab_round 2
echo "clocks before: $(clocks)" > $OUT/peer.txt
timeout 150 $B bench --shared $S --scenes cornell-box,sibenik,sponza-dabrovic --time 0.5 --spp 2 --peer driver-rt --kernel-stats --json /tmp/w/peer.json > /tmp/w/peer.md 2>&1
grep -E "^\| (cornell|sib|spo)|check|driver-rt|trace_rays|regenerate_paths" /tmp/w/peer.md | cut -c1-260 >> $OUT/peer.txt
# Sponza alone, then Sibenik alone, in separate processes (15 repeats of each set), twice.
for i in 1 2; do
  for sc in sponza-dabrovic sibenik; do
    c=$(clocks)
    timeout 60 $B bench --shared $S --scenes $sc --time 0.1 --spp 1 --repeats 15 --json /tmp/w/swing-$sc-$i.json > /tmp/w/swing-$sc-$i.md 2>/dev/null
    echo "$i $sc | $c | $(grep "^| $sc" /tmp/w/swing-$sc-$i.md | head -1 | cut -d'|' -f6-10 | tr -s ' ')" >> $OUT/swing.txt
  done
done
timeout 60 $S/bin/rt_peer-test > /tmp/w/rt_peer-test.txt 2>&1; echo "rt_peer test rc $?" >> /tmp/w/rt_peer-test.txt
tail -3 /tmp/w/rt_peer-test.txt > $OUT/rt_peer.txt
cp /tmp/w/peer.md $OUT/peer.md
cd /tmp/w && tar czf $OUT/wave5-run1.tar.gz *
echo "=== rt_peer"; cat $OUT/rt_peer.txt
echo "=== A/B (binary round | scene | primary | diffuse | random | NO | PR)"; cat $OUT/ab.txt
echo "=== swing (round scene | sm MHz, mem MHz, temp, power, pstate | bench row)"; cat $OUT/swing.txt
echo "=== validation (texel reads)"; cat $OUT/validation.txt
echo "=== peer"; cat $OUT/peer.txt
