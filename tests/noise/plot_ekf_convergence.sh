#!/bin/sh
# Plots the CSV of ekf_convergence into an SVG (docs/ekf-convergence.svg).
# Usage: tests/noise/plot_ekf_convergence.sh IN.csv OUT.svg
set -eu
in=$1
out=$2
sel() { # study parameter → rows of that study and parameter, CSV
  awk -F, -v s="$1" -v p="$2" '$1==s && $3==p' "$in"
}
case "$out" in
  *.png) term='pngcairo size 1100,800 font "sans,10"' ;;
  *) term='svg size 1100,800 dynamic font "sans,11"' ;;
esac
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
sel steps bias.x >"$tmp/b.csv"
sel steps scale_error.x >"$tmp/e.csv"
sel steps nonorthogonality.xy >"$tmp/p.csv"
sel dwell scale_error.x >"$tmp/d.csv"
gnuplot <<GP
set terminal $term
set output "$out"
set datafile separator ","
set datafile missing "nan"
set logscale y
set grid
set key top right font ",9"
set multiplot layout 2,2 title "EKF calibrator vs batch least squares, simulated sessions (N = 1e-3 m/s²/√Hz, K = 5e-5 m/s³/√Hz)"
set xlabel "steps"
set title "bias.x (m/s²)"
plot "$tmp/b.csv" u 2:5 w l lw 2 lc rgb "#1f77b4" t "EKF σ", \
     "" u 2:4 w p pt 7 ps 0.6 lc rgb "#1f77b4" t "EKF RMS error", \
     "" u 2:6 w p pt 4 ps 0.6 lc rgb "#2ca02c" t "plain EKF RMS error", \
     "" u 2:9 w l lw 2 dt 2 lc rgb "#d62728" t "batch LS σ", \
     "" u 2:8 w p pt 5 ps 0.6 lc rgb "#d62728" t "batch LS RMS error"
set title "scale\\\\_error.x"
plot "$tmp/e.csv" u 2:5 w l lw 2 lc rgb "#1f77b4" t "EKF σ", \
     "" u 2:4 w p pt 7 ps 0.6 lc rgb "#1f77b4" t "EKF RMS error", \
     "" u 2:6 w p pt 4 ps 0.6 lc rgb "#2ca02c" t "plain EKF RMS error", \
     "" u 2:9 w l lw 2 dt 2 lc rgb "#d62728" t "batch LS σ", \
     "" u 2:8 w p pt 5 ps 0.6 lc rgb "#d62728" t "batch LS RMS error"
set title "nonorthogonality.xy"
plot "$tmp/p.csv" u 2:5 w l lw 2 lc rgb "#1f77b4" t "EKF σ", \
     "" u 2:4 w p pt 7 ps 0.6 lc rgb "#1f77b4" t "EKF RMS error", \
     "" u 2:6 w p pt 4 ps 0.6 lc rgb "#2ca02c" t "plain EKF RMS error", \
     "" u 2:9 w l lw 2 dt 2 lc rgb "#d62728" t "batch LS σ", \
     "" u 2:8 w p pt 5 ps 0.6 lc rgb "#d62728" t "batch LS RMS error"
set logscale x
set xlabel "dwell per step (s), 24 steps"
set title "scale\\\\_error.x after 24 steps vs dwell"
plot "$tmp/d.csv" u 2:5 w lp lw 2 pt 7 lc rgb "#1f77b4" t "EKF σ", \
     "" u 2:4 w p pt 7 ps 0.8 lc rgb "#1f77b4" t "EKF RMS error", \
     "" u 2:9 w lp lw 2 dt 2 pt 5 lc rgb "#d62728" t "batch LS σ", \
     "" u 2:8 w p pt 5 ps 0.8 lc rgb "#d62728" t "batch LS RMS error"
unset multiplot
GP
