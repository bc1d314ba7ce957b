#!/usr/bin/env bash
# Draws DIR/figure1.png, figure2.png, figure3.png from DIR/trajectory.csv (a `chaintune simulate
# --out DIR` folder) in the manner of the paper's Figures 1-3: both subsystems' error states over
# 0-7 s ("the first step"), 7-22 s ("the second step") and 0-40 s ("general process"), with
# the paper's claimed settling instants (7 s, 22 s) marked.
set -euo pipefail
dir=${1:?usage: scripts/plot-paper-figures.sh DIR}
command -v gnuplot >/dev/null || { echo "gnuplot not installed: no figures" >&2; exit 0; }
# gnuplot runs in DIR and names its files relatively: the folder's name never enters the script
# (gnuplot substitutes backquoted commands even inside double-quoted strings).
cd "$dir"
figure() {  # figure N FROM TO TITLE
  gnuplot <<GP
set datafile separator ","
set terminal pngcairo size 1000,700 font ",10"
set output "figure$1.png"
set multiplot layout 2,1 title "Like the paper's Figure $1 ($4), measured on studies/paper"
set key outside right
set grid
set xrange [$2:$3]
set xlabel "t (s)"
set arrow 1 from 7, graph 0 to 7, graph 1 nohead dt 2 lc "black"
set arrow 2 from 22, graph 0 to 22, graph 1 nohead dt 2 lc "black"
set title "Subsystem 1 (dashed: the paper's 7 s and 22 s)"
plot 'trajectory.csv' using 1:2 every ::1 with lines lw 1.5 title "e1", "" using 1:3 every ::1 with lines lw 1.5 title "ut1"
set title "Subsystem 2"
plot 'trajectory.csv' using 1:4 every ::1 with lines lw 1.5 title "e2", \
     "" using 1:5 every ::1 with lines lw 1.5 title "xt3", "" using 1:6 every ::1 with lines lw 1.5 title "ut2"
unset multiplot
GP
}
figure 1 0 7 "first step, 0-7 s"
figure 2 7 22 "second step, 7-22 s"
figure 3 0 40 "general process, 0-40 s"
