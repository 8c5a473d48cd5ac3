#!/bin/sh
# The close-cameras study: every run of docs/close-cameras.md, on development seeds.
set -e
B=./target/release/examples/close_cameras
O=${1:?usage: study.sh OUTPUT_DIR (run from the repository root after cargo build --release -p experiments --example close_cameras)}
S20="--seeds 100..119 --checkpoints 200,500,1000,5000,10000"
L10="--seeds 100..109 --checkpoints 200,500,1000,5000,10000,50000,100000,200000"
T40="--seeds 100..139 --checkpoints 1000,5000,10000,50000"
# A. candidates, 20 seeds
for c in default close far; do
  $B --cameras $c $S20 --label robust > $O/a_${c}_robust.csv
  $B --cameras $c $S20 --whiten --label whiten > $O/a_${c}_whiten.csv
  $B --cameras $c $S20 --whiten --equal-spreads --label whiten-equal > $O/a_${c}_equal.csv
done
c=close
$B --cameras $c $S20 --whiten --gain4-widest --label whiten-gain4-widest > $O/a_${c}_gain4.csv
$B --cameras $c $S20 --whiten --init-raw --label whiten-init-raw > $O/a_${c}_initraw.csv
$B --cameras $c $S20 --whiten --from-targets 2000 --label whiten-targets2000 > $O/a_${c}_targets.csv
$B --cameras $c $S20 --whiten --adapt 1000:2000 --label whiten-adapt > $O/a_${c}_adapt.csv
$B --cameras $c $S20 --explore 0.03:200000:0.003 --label explore-decay > $O/a_${c}_decay.csv
$B --cameras $c $S20 --explore 0.03:1000000000000 --label explore-forever > $O/a_${c}_forever.csv
$B --cameras $c $S20 --recipe paper --label paper > $O/a_${c}_paper.csv
$B --cameras $c $S20 --recipe paper --whiten --label paper-whiten > $O/a_${c}_paper_whiten.csv
# B. bodies, 20 seeds
for body in links-equal links-reversed seven ur5 panda; do for c in default close; do
  $B --body $body --cameras $c $S20 --label robust > $O/b_${body}_${c}_robust.csv
  $B --body $body --cameras $c $S20 --whiten --label whiten > $O/b_${body}_${c}_whiten.csv
done; done
# C. long runs, 10 seeds
for c in default close far; do
  $B --cameras $c $L10 --label robust > $O/c_${c}_robust.csv
  $B --cameras $c $L10 --whiten --label whiten > $O/c_${c}_whiten.csv
done
c=close
$B --cameras $c $L10 --whiten --equal-spreads --label whiten-equal > $O/c_${c}_equal.csv
$B --cameras $c $L10 --whiten --adapt 1000:2000 --label whiten-adapt > $O/c_${c}_adapt.csv
$B --cameras $c $L10 --explore 0.03:200000:0.003 --label explore-decay > $O/c_${c}_decay.csv
$B --cameras $c $L10 --explore 0.03:1000000000000 --label explore-forever > $O/c_${c}_forever.csv
# D. tails, 40 seeds
for c in default close; do
  $B --cameras $c $T40 --label robust > $O/d_${c}_robust.csv
  $B --cameras $c $T40 --whiten --label whiten > $O/d_${c}_whiten.csv
done
echo done
