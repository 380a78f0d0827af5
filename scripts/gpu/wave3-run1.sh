#!/bin/bash
# One call (#13, session 7): 48-byte triangle records (this binary) against the 36-byte
# ones (.gpu/binz/t36.gz, built one commit before), alternating in rounds on one card,
# on primary, diffuse and random rays; then the driver-rt peer with the diffuse set, the
# rt_peer test, both binaries' kernel statistics, and persistent threads with dynamic ray
# fetch at three launch sizes against one lane per ray (same process).
#   bash scripts/gpu/wave3-run1.sh          carry: .gl, .gpu, target/release/pathregen
for f in .gl/*.deb; do dpkg -x $f / >/dev/null 2>&1; done; ldconfig
S=$PWD/.gpu; mkdir -p /tmp/bin; cp target/release/pathregen /tmp/bin/t48
gunzip -c $S/binz/t36.gz > /tmp/bin/t36; chmod +x /tmp/bin/t36
/tmp/bin/t48 devices > /dev/null 2>&1 || export VK_DRIVER_FILES=/usr/local/nvidia/share/vulkan/icd.d/nvidia_icd.json
cd $OUT; /tmp/bin/t48 devices > devices.txt 2>&1; nvidia-smi >> devices.txt 2>&1; head -3 devices.txt
for v in t36 t48; do
  timeout 40 /tmp/bin/$v bench --shared $S --scenes sibenik --time 0.3 --spp 2 --kernel-stats 2>/dev/null \
    | grep -E "trace_rays|regenerate_paths" | sed "s|^|$v: |" >> kernel-stats.txt
done
for r in 1 2 3; do
  for v in t36 t48; do
    timeout 90 /tmp/bin/$v bench --shared $S --scenes cornell-box,sibenik,sponza-dabrovic --time 0.5 --spp 2 --json bench-$v-$r.json > bench-$v-$r.md 2>/dev/null
    grep '^| [cs]' bench-$v-$r.md | cut -d'|' -f2,6,7,8,9,10 | tr -s ' ' | sed "s|^|$v $r |" >> ab.txt
  done
done
for L in 67584 135168 270336; do
  timeout 90 /tmp/bin/t48 bench --shared $S --scenes cornell-box,sibenik,sponza-dabrovic --time 0.3 --spp 1 --persistent-lanes $L --json persistent-$L.json > persistent-$L.md 2>/dev/null
  grep -A12 "^persistent threads" persistent-$L.md | grep '^| [cs]' | sed "s|^|$L |" >> persistent.txt
done
timeout 120 /tmp/bin/t48 bench --shared $S --scenes cornell-box,sibenik,sponza-dabrovic --time 0.3 --spp 2 --peer driver-rt --json peer.json > peer.md 2>&1
timeout 60 $S/bin/rt_peer-test > rt_peer-test.txt 2>&1; echo "rt_peer test rc $?" >> rt_peer-test.txt
tar czf wave3-run1.tar.gz *.md *.json *.txt
echo "=== kernel stats"; cut -c1-150 kernel-stats.txt
echo "=== peer"; grep -E "^\| (cornell|sib|spo)|check" peer.md | cut -c1-220
tail -2 rt_peer-test.txt
echo "=== persistent (lanes | scene | set | one lane per ray | persistent | ratio | hit/miss differs | other triangle)"; cat persistent.txt
echo "=== A/B (binary round | scene | primary | diffuse | random | NO | PR)"; cat ab.txt
ls | grep -v "tar.gz$" | xargs rm -f
