#!/usr/bin/env bash
# Measures and draws the lanes engine against the scalar path into results/lanes/:
#   bench.json    Google Benchmark: eight paper runs, scalar and lanes in turn on every target, 1 thread
#   speed.png     time per run and speed-up per target
#   accuracy.csv  400 random studies (chaintune_lanes_accuracy)
#   accuracy.png  how far the lanes depart from the scalar path, against 1 ulp of its maths
# Run after scripts/build.sh, on a quiet machine (the timings are the machine's).
set -euo pipefail
cd "$(dirname "$0")/.."
out=results/lanes
mkdir -p "$out"
build/bench/chaintune_bench --benchmark_filter='BM_Lanes/' --benchmark_repetitions=5 \
  --benchmark_report_aggregates_only=true --benchmark_out="$out/bench.json" --benchmark_out_format=json >/dev/null
build/bench/chaintune_lanes_accuracy "$out/accuracy.csv" 400 | tee "$out/accuracy.txt"
command -v gnuplot >/dev/null || { echo "gnuplot not installed: no figures" >&2; exit 0; }
# Median time per run (ms) of each benchmark, as "name ms" lines.
python3 - "$out/bench.json" > "$out/speed.dat" <<'PY'
import json, sys
b = json.load(open(sys.argv[1]))
rows = [x for x in b["benchmarks"] if x.get("aggregate_name") == "median"]
for x in rows:
    print(f'"{x["run_name"].split("/")[1]}" {x["scalar_ms"]:.3f} {x["lanes_ms"]:.3f} {x["speedup"]:.2f}')
PY
cpu=$(python3 -c "import json;c=json.load(open('$out/bench.json'))['context'];print(c['num_cpus'], 'CPUs at', int(c['mhz_per_cpu']), 'MHz')")
gnuplot <<GP
set terminal pngcairo size 900,520 font ",11"
set output "$out/speed.png"
set title "One 40 s run of the paper study at 1 kHz, one thread, per SIMD target\n(medians of 5; $cpu)"
set style data histograms
set style histogram clustered gap 1
set style fill solid 0.8 border -1
set ylabel "time per run (ms)"
set yrange [0:*]
set grid ytics
set key top left
plot "$out/speed.dat" using 2:xtic(1) lc rgb "#bbbbbb" title "scalar path", \
     "" using 3 lc rgb "#4477aa" title "lanes", \
     "" using (\$0 + 0.17):(\$3):(sprintf("%.2fx", \$4)) with labels offset 0,0.8 notitle
GP
gnuplot <<GP
set datafile separator ","
set terminal pngcairo size 900,640 font ",11"
set output "$out/accuracy.png"
set title "Lanes against the scalar path on 401 studies: departure in units of the bounds\n(settling 1e-3 s, peak torque and ITAE 1e-6 relative; floor 1e-4; <= 1 is within)"
set logscale xy
set xrange [1e-4:1e4]
set yrange [1e-4:1e4]
set xlabel "scalar path with every pow, sin and cos 1 ulp larger"
set ylabel "lanes engine (vector maths)"
set grid
set key top left
f(x) = (x < 1e-4 ? 1e-4 : x)
set arrow from 1,1e-4 to 1,1e4 nohead dt 2 lc "gray"
set arrow from 1e-4,1 to 1e4,1 nohead dt 2 lc "gray"
plot "$out/accuracy.csv" using (f(\$12)):(f(\$11)) every ::1 with points pt 7 ps 0.7 lc rgb "#4477aa" title "a study", \
     x with lines dt 3 lc "black" title "equal", 10*x with lines dt 2 lc "#cc6677" title "10 times"
GP
echo "wrote $out/speed.png and $out/accuracy.png" >&2
