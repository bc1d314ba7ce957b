#!/usr/bin/env bash
# Draws DIR/errors.png from DIR/trajectory.csv (a `chaintune simulate --out DIR` folder):
# the error states of both subsystems and the torques against time, with gnuplot.
set -euo pipefail
dir=${1:?usage: scripts/plot-run.sh DIR}
command -v gnuplot >/dev/null || { echo "gnuplot not installed: no figure" >&2; exit 0; }
tol=$(sed -n 's/.*"tolerance": \([0-9.eE+-]*\).*/\1/p' "$dir/summary.json" | head -1)
# gnuplot runs in DIR and names its files relatively: the folder's name never enters the script
# (gnuplot substitutes backquoted commands even inside double-quoted strings).
cd "$dir"
gnuplot <<GP
set datafile separator ","
set terminal pngcairo size 1100,800 font ",10"
set output 'errors.png'
set multiplot layout 3,1
set key outside right
set grid
set xlabel "t (s)"
set title "Subsystem 1 (e1, ut1); settling band +-$tol"
plot 'trajectory.csv' using 1:2 every ::1 with lines title "e1", \
     "" using 1:3 every ::1 with lines title "ut1", $tol with lines dt 2 lc "gray" notitle, -$tol with lines dt 2 lc "gray" notitle
set title "Subsystem 2 (e2, xt3, ut2)"
plot 'trajectory.csv' using 1:4 every ::1 with lines title "e2", \
     "" using 1:5 every ::1 with lines title "xt3", "" using 1:6 every ::1 with lines title "ut2"
set title "Applied torques"
plot 'trajectory.csv' using 1:7 every ::1 with lines title "tau1", "" using 1:8 every ::1 with lines title "tau2"
unset multiplot
GP
