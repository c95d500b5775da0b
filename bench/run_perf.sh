#!/usr/bin/env bash
# Side-by-side performance cases of docs/performance.md: each flexwing command and its Python
# reference timed as whole processes in one run (hyperfine, medians of $RUNS runs after one
# warm-up), printed as the table the document carries, with date, commit, machine and load.
#
#   bash bench/run_perf.sh [pk] [frf] [pipeline]      (all three without arguments)
#
# Needs target/release/flexwing (cargo build --release), hyperfine, python3 with numpy, scipy,
# matplotlib. FLEXWING=path overrides the binary, RUNS=n the number of runs.
set -euo pipefail
fw=${FLEXWING:-target/release/flexwing}
runs=${RUNS:-5}
cases=("$@")
[ ${#cases[@]} -eq 0 ] && cases=(pk frf pipeline)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

commit=$(git rev-parse --short HEAD)
git diff --quiet HEAD -- crates bench || commit="$commit + uncommitted changes"
echo "$(date -u '+%Y-%m-%d %H:%M') UTC, commit $commit, $(nproc) CPUs ($(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs)), load average $(cut -d' ' -f1-3 /proc/loadavg) at the start"
echo

# time NAME COMMAND...: median, min and max wall time (s) of the whole process.
time_it() {
    local name=$1
    shift
    hyperfine -N --warmup 1 --runs "$runs" --export-json "$tmp/$name.json" "$@" >/dev/null 2>&1 ||
        hyperfine -N --warmup 1 --runs "$runs" --export-json "$tmp/$name.json" "$@" >&2
    python3 -c "import json,sys; r=json.load(open(sys.argv[1]))['results'][0]; print(r['median'], r['min'], r['max'], r['user'] + r['system'])" "$tmp/$name.json"
}
# row CASE FLEXWING_TIMES REFERENCE_TIMES REFERENCE_NAME GOAL
row() {
    python3 - "$@" <<'EOF'
import sys
case, fw, ref, ref_name, goal = sys.argv[1:6]
f = [float(x) for x in fw.split()]
r = [float(x) for x in ref.split()]
ms = lambda s: f"{1e3 * s:.1f} ms" if s < 1 else f"{s:.2f} s"
print(f"| {case} | {ms(f[0])} ({ms(f[1])}–{ms(f[2])}), CPU {ms(f[3])} | {ref_name} {ms(r[0])} ({ms(r[1])}–{ms(r[2])}) | "
      f"**{r[0] / f[0]:.1f}×** | {goal} |")
EOF
}

echo "| case (whole processes: wall medians of $runs, min–max; CPU = user + system, mean) | flexwing | reference | ratio | goal |"
echo "|---|---|---|---|---|"
for c in "${cases[@]}"; do
    case $c in
    pk)
        for grid in 5:200:200 50:300:200; do
            f=$(time_it "pk_fw_$grid" "$fw flutter examples/goland_wing.toml --speeds $grid --modes 10 --json")
            r=$(time_it "pk_ref_$grid" "python3 bench/pk_reference.py --speeds $grid --reference-only")
            row "Goland p-k, 200 speeds ($grid m/s) × 10 modes" "$f" "$r" "bench/pk_reference.py" "≥ 50×"
        done
        ;;
    frf)
        "$fw" --force --set segment.1.elements=999 matrices --out "$tmp/wing999.npz" >/dev/null 2>&1
        python3 -c "import sys; sys.path.insert(0, 'bench'); import frf_reference; open(sys.argv[1], 'w').write(frf_reference.CHILD)" "$tmp/child.py"
        r=$(time_it frf_ref "python3 $tmp/child.py $tmp/wing999.npz 1000_v 5.0 1500.0 2000")
        cmd="$fw --set segment.1.elements=999 frf --omega 5.0:1500.0:2000:log --input 1000.v --output 1000.v --json"
        f=$(time_it frf_fw "$cmd")
        row "direct FRF, 999 elements, 2000 frequencies, one in/out (default threads)" "$f" "$r" "scipy splu loop" "≥ 10×, stable"
        f=$(RAYON_NUM_THREADS=1 time_it frf_fw1 "$cmd")
        row "the same, RAYON_NUM_THREADS=1" "$f" "$r" "scipy splu loop" "≥ 10×, stable"
        ;;
    pipeline)
        "$fw" --force matrices --out "$tmp/wing.npz" >/dev/null 2>&1
        mkdir -p "$tmp/fig"
        pipe="bash -c '$fw --force modes --plot $tmp/fig/m.png >/dev/null && $fw --force frf --input 5.v --output 5.v --plot $tmp/fig/b.png >/dev/null && $fw --force simulate --input 5.v --signal chirp:0:25:10 --output 5.v.acc --dt 1e-3 --plot $tmp/fig/c.png >/dev/null'"
        f=$(time_it pipe_fw "$pipe")
        r=$(time_it pipe_ref "python3 bench/pipeline_reference.py $tmp/wing.npz $tmp/fig")
        row "paper pipeline: modes, 2000-point Bode, 10 s chirp, three PNGs (three processes)" "$f" "$r" "numpy/scipy/matplotlib" "≥ 40×"
        for fig in "modes --plot" "frf --input 5.v --output 5.v --plot" "simulate --input 5.v --signal chirp:0:25:10 --output 5.v.acc --dt 1e-3 --plot"; do
            p=$(time_it fig_png "$fw --force $fig $tmp/fig/x.png")
            s=$(time_it fig_svg "$fw --force $fig $tmp/fig/x.svg")
            python3 -c "import sys; p, s = ([float(v) for v in x.split()] for x in sys.argv[1:3]); print(f'|   {sys.argv[3]}: PNG {1e3*p[0]:.1f} ms (CPU {1e3*p[3]:.1f} ms), the same as SVG {1e3*s[0]:.1f} ms (CPU {1e3*s[3]:.1f} ms) | | | | |')" "$p" "$s" "${fig%% *}"
        done
        ;;
    *) echo "unknown case $c (pk, frf, pipeline)" >&2; exit 2 ;;
    esac
done
echo
echo "load average $(cut -d' ' -f1-3 /proc/loadavg) at the end"
if [[ " ${cases[*]} " == *" pk "* ]]; then
    # Where the p-k time goes: the stages and the solver's work counters, with the default
    # threads and with one.
    for t in "" 1; do
        echo "  5:200:200 m/s, ${t:-default} thread(s):"
        RAYON_NUM_THREADS=$t "$fw" --verbose flutter examples/goland_wing.toml --speeds 5:200:200 --modes 10 --json 2>&1 >/dev/null | grep -E "timing: (pk|modes)" | sed 's/^/    /'
    done
fi
