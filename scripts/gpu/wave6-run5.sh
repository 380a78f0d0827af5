#!/bin/bash
# One call (#13, session 10): the paper's Table 1 measured warm for the first time
# (table1's new warm-up, 64 spp on GPUs), path tracing and BDPT, and bench's defaults,
# on the three shared scenes. The cold Table 1 of earlier folders is not comparable.
#   bash scripts/gpu/wave6-run5.sh     carry: .gl, .gpu, target/release/pathregen
for f in .gl/*.deb; do dpkg -x $f / >/dev/null 2>&1; done; ldconfig
S=$PWD/.gpu; B=$PWD/target/release/pathregen; mkdir -p /tmp/w
$B devices > /dev/null 2>&1 || export VK_DRIVER_FILES=/usr/local/nvidia/share/vulkan/icd.d/nvidia_icd.json
$B devices 2>&1 | head -1
cd /tmp/w
timeout 240 $B table1 --shared $S --scenes cornell-box,sibenik,sponza-dabrovic --json table1.json --markdown table1.md > table1.out 2>&1; echo "table1 rc $?" >> rc.txt
timeout 150 $B table1 --shared $S --scenes cornell-box,sibenik,sponza-dabrovic --integrator bdpt --json table1-bdpt.json --markdown table1-bdpt.md > table1-bdpt.out 2>&1; echo "table1 bdpt rc $?" >> rc.txt
timeout 150 $B bench --shared $S --json bench.json > bench.md 2> bench.err; echo "bench rc $?" >> rc.txt
cp table1.md table1-bdpt.md bench.md rc.txt $OUT/ 2>/dev/null
tar czf $OUT/wave6-run5.tar.gz *
cat rc.txt; echo "=== table1"; cut -c1-330 table1.md; echo "=== table1 bdpt"; cut -c1-250 table1-bdpt.md; echo "=== bench"; grep -E "^\| (cornell|sib|spo)|^device" bench.md | cut -c1-300
