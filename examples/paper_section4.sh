#!/usr/bin/env bash
# The seed paper's §4 studies on the built-in wing (node 5 = tip), as flexwing commands.
# Run from the repository root after `cargo build --release`.
set -euo pipefail
fw=${FLEXWING:-target/release/flexwing}
out=${1:-paper_section4}
mkdir -p "$out"
# Fig. 11: Bode of tip force / tip torque to tip deflection / twist.
$fw --force frf --input 5.v --input 5.phi --output 5.v --output 5.phi --plot "$out/fig11_bode.png" --csv "$out/fig11_bode.csv"
# Fig. 12: chirp 0-25 Hz force at node 5 (first and second bending peaks).
$fw --force simulate --input 5.v --signal chirp:0:25:10 --output 5.v.acc --output 5.v --dt 1e-3 --plot "$out/fig12_chirp_force.png" --csv "$out/fig12.csv"
# Fig. 13: chirp 10-30 Hz torque at node 5 (first torsion mode).
$fw --force simulate --input 5.phi --signal chirp:10:30:10 --output 5.phi.acc --output 5.phi --dt 1e-3 --plot "$out/fig13_chirp_torque.png" --csv "$out/fig13.csv"
# Fig. 14: 59.4 Hz sine force at node 5 (third bending), accelerations of all nodes.
$fw --force simulate --input 5.v --signal sine:59.4 --duration 1 --dt 2e-4 --output 2.v.acc --output 3.v.acc --output 4.v.acc --output 5.v.acc --plot "$out/fig14_sine.png" --csv "$out/fig14.csv"
