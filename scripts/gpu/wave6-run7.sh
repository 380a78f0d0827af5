#!/bin/bash
# One call (#13, session 10): the 1M and 10M triangle goal, measured warm: bench --scaling
# over generated scenes of 1e5, 1e6 and 1e7 triangles, then Sibenik in a second process,
# both with bench's GPU defaults (0.3 s warm-up, 64 spp, 512x512).
#   bash scripts/gpu/wave6-run7.sh     carry: .gl, .gpu, target/release/pathregen
for f in .gl/*.deb; do dpkg -x $f / >/dev/null 2>&1; done; ldconfig
S=$PWD/.gpu; B=$PWD/target/release/pathregen; mkdir -p /tmp/w
$B devices > /dev/null 2>&1 || export VK_DRIVER_FILES=/usr/local/nvidia/share/vulkan/icd.d/nvidia_icd.json
$B devices 2>&1 | head -1
timeout 400 $B bench --shared $S --scaling 1e5,1e6,1e7 --json /tmp/w/scaling.json > /tmp/w/scaling.md 2> /tmp/w/scaling.err; echo "scaling rc $?" >> /tmp/w/rc.txt
timeout 120 $B bench --shared $S --scenes sibenik --time 0.1 --json /tmp/w/sibenik.json > /tmp/w/sibenik.md 2> /tmp/w/sibenik.err; echo "sibenik rc $?" >> /tmp/w/rc.txt
cp /tmp/w/scaling.md /tmp/w/sibenik.md /tmp/w/rc.txt $OUT/
cd /tmp/w && tar czf $OUT/wave6-run7.tar.gz *
cat rc.txt; echo "=== scaling"; cat scaling.md | cut -c1-250; echo "=== sibenik"; grep -E "^\| sib|^device" sibenik.md | cut -c1-250
