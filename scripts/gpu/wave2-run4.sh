#!/bin/bash
# One call: the driver-rt peer (scripts/gpu/driver-rt-peer.sh, validation run first), the
# wavefront's path state AoS (.gpu/binz/pr-aos.gz, built at 4a31bf3) against SoA (this
# binary) in alternating rounds, and Fig. 4 for Sponza (1 s and 10 s, raw and filtered).
# Carried: .gl (with vulkan-validationlayers), .gpu, target/release/pathregen.
for f in .gl/*.deb; do dpkg -x $f / >/dev/null 2>&1; done; ldconfig
B=$PWD/target/release/pathregen; S=$PWD/.gpu
$B devices > /dev/null 2>&1 || export VK_DRIVER_FILES=/usr/local/nvidia/share/vulkan/icd.d/nvidia_icd.json
# The driver-rt peer (as scripts/gpu/driver-rt-peer.sh, with shorter limits): validation first.
( cd $OUT; $B devices > devices.txt 2>&1
  PATHREGEN_VALIDATION=1 timeout 60 $B bench --shared $S --peer driver-rt --scenes cornell-box,sibenik \
    --rays 262144 --repeats 2 --width 64 --height 64 --spp 1 --time 0.2 > validation.md 2>&1
  timeout 60 $S/bin/rt_peer-test --nocapture > rt-peer-test.txt 2>&1
  timeout 150 $B bench --shared $S --peer driver-rt --scenes cornell-box,sibenik,sponza-dabrovic --time 0.5 --spp 2 \
    --json bench-driver-rt.json > bench-driver-rt.md 2> bench-driver-rt.err
  { echo "=== validation"; grep -E "driver-rt|rror" validation.md | cut -c1-500 | head -20; echo "=== rt_peer test"; tail -5 rt-peer-test.txt;
    echo "=== stderr"; tail -5 bench-driver-rt.err; echo "=== bench"; cat bench-driver-rt.md; } > peer-summary.txt )
gunzip -c $S/binz/pr-aos.gz > /tmp/pr-aos; chmod +x /tmp/pr-aos
HERE=$(realpath "$(dirname "$0")"); R=$OUT/r; mkdir -p $R; cd $R
. "$HERE/wavefront-ab.sh"
wavefront_round 1 /tmp/pr-aos $B
timeout 30 $B render $SPO --width 1280 --height 720 --time 10 --filter --preview-dir fig4-sponza -o fig4-sponza-10s.exr > fig4-sponza.txt 2>&1
timeout 20 $B render $SPO --width 1280 --height 720 --time 1 --filter -o fig4-sponza-1s.exr > fig4-sponza-1s.txt 2>&1
timeout 30 $B render $SIB --width 1280 --height 720 --time 10 --filter --preview-dir fig4-sibenik -o /tmp/s.exr > fig4-sibenik.txt 2>&1
mkdir -p fig4; mv fig4-sponza-*.png fig4/; cp fig4-sponza/0001-* fig4-sibenik/0001-* fig4/ 2>/dev/null; cp fig4-sponza/0003-* fig4-sibenik/0003-* fig4/ 2>/dev/null
ls fig4-sponza fig4-sibenik > fig4/previews.txt; cp fig4-sponza.txt fig4-sponza-1s.txt fig4-sibenik.txt fig4/
rm -rf fig4-sponza fig4-sibenik *.exr
cd $OUT; tar czf r.tar.gz r; tar czf peer.tar.gz bench-driver-rt.* validation.md rt-peer-test.txt devices.txt nvidia-smi.txt 2>/dev/null
cat peer-summary.txt | cut -c1-400 | tail -40
echo "=== wavefront AoS vs SoA (1024x1024, 16 spp)"; cat r/wavefront-ab.txt
echo "=== fig4"; grep -E "samples per pixel|Mrays|previews" r/fig4/*.txt; cat r/fig4/previews.txt | head -20; du -sh r.tar.gz
# What comes back is 8 files at most: keep the two tarballs and the summary.
rm -rf r; rm -f bench-driver-rt.* validation.md rt-peer-test.txt devices.txt nvidia-smi.txt
