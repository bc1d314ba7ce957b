#!/usr/bin/env bash
# Regenerates every committed result in results/ from the studies (about 25 minutes on 2 cores).
# Each command is the one the study's README documents.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/build.sh >&2
ct=build/apps/chaintune
step() { echo "== $*" >&2; }

step "paper: one run, its figures, the verification report, the readings of the paper"
$ct simulate studies/paper/study.toml --out results/paper/simulate --force -q
scripts/plot-run.sh results/paper/simulate
scripts/plot-paper-figures.sh results/paper/simulate
$ct verify studies/paper/study.toml --out results/paper --force -q >/dev/null
$ct sweep studies/paper/readings.toml --out results/paper/readings --force -q >/dev/null

step "lane_change and recorded: one run each, with its figure"
for s in lane_change recorded; do
  $ct simulate studies/$s/study.toml --out results/$s --force -q
  scripts/plot-run.sh results/$s
done

step "tuning (about 70 s), and hand changes of the l_i against it on unseen scenarios (about 3 minutes)"
$ct tune studies/tuning/study.toml --out results/tuning --force -q >/dev/null
build/bench/chaintune_hand_changes studies/tuning/study.toml results/tuning/tuned.toml results/tuning/hand_changes.csv

step "baselines (with the tuned gains of results/tuning) and sampling (sweeps)"
$ct sweep studies/baselines/sweep.toml --out results/baselines --force -q >/dev/null
$ct sweep studies/sampling/sweep.toml --out results/sampling --force -q >/dev/null

step "robust tuning (about 3 minutes), its report and its verification"
$ct tune studies/robust_tuning/study.toml --out results/robust_tuning --force -q >/dev/null
$ct report results/robust_tuning -q
$ct verify results/robust_tuning/tuned.toml --out results/robust_tuning/verify --force -q >/dev/null

step "the Pareto front (about 7 minutes; it reads results/tuning and results/robust_tuning's designs)"
$ct tune studies/front/study.toml --out results/front --force -q >/dev/null

step "robustness of the paper's, the tuned and the robust-tuned gains (same samples)"
$ct montecarlo studies/robustness/study.toml --out results/robustness/paper --force -q >/dev/null
$ct montecarlo studies/robustness/study.toml --gains-from results/tuning/tuned.toml \
  --out results/robustness/tuned --force -q >/dev/null
$ct montecarlo studies/robustness/study.toml --gains-from results/robust_tuning/tuned.toml \
  --out results/robustness/robust --force -q >/dev/null

step "flagship pipeline (about 4.5 minutes)"
$ct pipeline studies/flagship/pipeline.toml --out results/flagship --force -q

step "done: results/"
