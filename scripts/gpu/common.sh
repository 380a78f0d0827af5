# Shared steps of the one-call GPU scripts (source it from the repository root on the
# device machine). W: the work folder; R=$W/res holds the results; BINS: binaries named
# .gpu/binz/NAME.gz; OUT: the device tool's folder that comes back.

# Installs the Vulkan loader from .gl, unpacks BINS into W and points the loader at the
# NVIDIA driver if it does not find a device.
gpu_setup() {
  for f in .gl/*.deb; do dpkg -x $f / >/dev/null 2>&1; done; ldconfig
  S=$PWD/.gpu; R=$W/res; mkdir -p $R
  local b; for b in $BINS; do gzip -dc .gpu/binz/$b.gz > $W/$b; chmod +x $W/$b; done
  set -- $BINS
  $W/$1 devices > /dev/null 2>&1 || export VK_DRIVER_FILES=/usr/local/nvidia/share/vulkan/icd.d/nvidia_icd.json
  nvidia-smi --query-gpu=name,uuid,driver_version --format=csv,noheader | tee $OUT/card.txt
}

# Packs the results so far into $OUT/results.tar.gz (a call returns few files).
gpu_pack() { (cd $W && tar czf $OUT/results.tar.gz res); }

# bench on the three shared scenes with each of BINS in ROUNDS (2) alternating rounds:
# kernel statistics in the first, BENCH_ROUND2 in the others (default: refilling lanes;
# set it empty for none). BENCH_TIMEOUT: seconds a bench may take (100).
gpu_bench_rounds() {
  local r b ks
  for r in $(seq ${ROUNDS:-2}); do for b in $BINS; do
    ks=${BENCH_ROUND2---persistent-lanes 135168}; [ $r = 1 ] && ks="--kernel-stats"
    timeout ${BENCH_TIMEOUT:-100} $W/$b bench --shared $S --scenes cornell-box,sibenik,sponza-dabrovic --time 0.5 $ks --json $R/bench-$b-$r.json > $R/bench-$b-$r.md 2>&1
    echo "$b $r rc $?" >> $OUT/ab.txt
    grep -E "^\| (cornell|sibenik|sponza)" $R/bench-$b-$r.md | sed "s/^/$b r$r /" >> $OUT/ab.txt
    grep -E "Register Count" $R/bench-$b-$r.md | sed "s/^/$b /" >> $OUT/kernel-stats.txt
  done; gpu_pack; done
}

# Table 1 on the three shared scenes with each of BINS (TABLE1_TIMEOUT: 100 s each).
gpu_table1() {
  local b; for b in $BINS; do
    timeout ${TABLE1_TIMEOUT:-100} $W/$b table1 --shared $S --scenes cornell-box,sibenik,sponza-dabrovic --markdown $R/table1-$b.md > $R/table1-$b.out 2>&1; echo "table1 $b rc $?"
  done; gpu_pack
}

# The short tables printed last: Table 1's NO, PR, regeneration utilization and
# wavefront columns; bench's rows; refilling lanes; the megakernels' registers.
gpu_summary() {
  local b
  for b in $BINS; do echo "=== table1 $b: scene | variant | NO | PR | PR regen util | WF | WF/PR"; grep -E "^\| (cornell|sib|spo)" $R/table1-$b.md | cut -d'|' -f2,3,8,9,13,16,17 | cut -c1-140; done
  echo "=== bin round | scene | tris | shading | BVH ms | primary | diffuse | random | NO | PR"
  grep -v " rc " $OUT/ab.txt | sed -E 's/\| [a-z +,]*(textures|specular|lambert)[a-z +,]* \|/|/' | cut -d'|' -f1-10 | cut -c1-150
  grep rc $OUT/ab.txt | tr '\n' ' '; echo
  for b in $BINS; do grep -E "^\| [a-z-]+ \| (primary|diffuse|random) \|" $R/bench-$b-2.md 2>/dev/null | sed "s/^/$b refill /"; done
  grep -E "regenerate_paths|close_paths" $OUT/kernel-stats.txt | sed -E 's/, Binary Size [0-9]+, Stack Size 0//; s/, Local Memory Size ([0-9]+)/ local \1/; s/Shared Memory Size/smem/' | cut -c1-150
}

# Each of BINS' driver statistics of BDPT's kernels, from a short bench on the three
# shared scenes, into $OUT/regs.txt.
gpu_bdpt_kernel_stats() {
  local b; for b in $BINS; do
    timeout 60 $W/$b bench --shared $S --scenes cornell-box,sibenik,sponza-dabrovic --kernel-stats --rays 65536 --repeats 1 --spp 1 --time 0.1 --warm-up 0 > $R/stats-$b.md 2>&1
    echo "stats $b rc $?" >> $OUT/ab.txt
    grep -E "eye_paths|light_paths" $R/stats-$b.md | sed -E "s/, Binary Size [0-9]+, Stack Size 0//; s/^/$b /" >> $OUT/regs.txt
  done; gpu_pack
}

# Table 1 of BDPT on the three shared scenes with each of BINS in two alternating
# rounds, then its short table in $OUT/bdpt.txt.
gpu_bdpt_table1_rounds() {
  local r b f
  for r in 1 2; do for b in $BINS; do
    timeout 110 $W/$b table1 --shared $S --scenes cornell-box,sibenik,sponza-dabrovic --integrator bdpt --markdown $R/table1-bdpt-$b-$r.md > $R/table1-bdpt-$b-$r.out 2>&1
    echo "table1 bdpt $b $r rc $?" >> $OUT/ab.txt
  done; gpu_pack; done
  for f in $R/table1-bdpt-*.md; do echo "=== $(basename $f .md): scene | variant | lm | NO | PR | S | PR regen util"; grep -E "^\| (cornell|sib|spo)" $f | cut -d'|' -f2,3,7,8,9,10,13; done > $OUT/bdpt.txt
}
