#!/usr/bin/env bash
# mcvar beside its peers, one thread, on the same points (benches/peers/README
# lines in benches/README.md): the angular spectrum on S² against ducc0's
# sht.adjoint_synthesis_general (a NUFFT on the doubled sphere, then a
# Legendre step) at N = 4096, 16384, 49152 with L = 4⌈√N⌉ + 16, and the torus
# periodogram against FINUFFT's type 1 at N = 16384, K = 128. Accuracy is
# against mcvar's exact estimators (the direct SH sum; the exact periodogram).
# Not part of `cargo test` or .ci/run. Needs python3 with venv and network for
# pip on the first run; the venv is ${MCVAR_PEERS_VENV:-target/peers-venv}.
# Usage: [MCVAR_PEERS_ROUNDS=3] benches/peers/run.sh [> benches/peers/latest.txt]
set -euo pipefail
cd "$(dirname "$0")/../.."
VENV=${MCVAR_PEERS_VENV:-target/peers-venv}
if [ ! -x "$VENV/bin/python" ]; then
    python3 -m venv "$VENV"
fi
"$VENV/bin/pip" install -q "ducc0==0.42.0" "finufft==2.5.1" "numpy==2.4.6"
cargo build --release -q --bin mcvar --example peer_times
MCVAR=target/release/mcvar
TIMES=target/release/examples/peer_times
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
export RAYON_NUM_THREADS=1 OMP_NUM_THREADS=1
echo "# mcvar vs peers, one thread, $(date -u +%Y-%m-%d) on $(uname -m), $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //')"
echo "# mcvar $(git describe --always --dirty), $("$VENV/bin/pip" list 2>/dev/null | grep -Ei '^(ducc0|finufft|numpy) ' | tr -s ' ' | paste -sd, -)"
echo "# load average at start: $(cut -d' ' -f1-3 /proc/loadavg) on $(nproc --all) cores (other jobs disturb the times)"
ROUNDS=${MCVAR_PEERS_ROUNDS:-3}
echo "# seconds per spectrum: the best over $ROUNDS rounds of each row's best of 3 after a warm-up (direct: once); the"
echo "# rounds interleave the tools, mcvar first in odd rounds and the peer first in even ones, so that load from"
echo "# outside falls on both; error: max over l (ω) of |P~ - P|/P against mcvar's exact estimator"
# Runs the two commands given as strings, in the order of round $1's parity.
both() {
    if [ $(($1 % 2)) -eq 1 ]; then eval "$2"; eval "$3"; else eval "$3"; eval "$2"; fi
}
for n in 4096 16384 49152; do
    root=$(python3 -c "import math; print(math.isqrt($n - 1) + 1)")
    "$MCVAR" sample --domain sphere --sampler white --n "$n" --realizations 1 --seed 2015 --format npy \
        > "$WORK/s$n.npy" 2>/dev/null
    # The two-thread rows (N ≥ 16384 only): 4 realizations.
    [ "$n" -lt 16384 ] || "$MCVAR" sample --domain sphere --sampler white --n "$n" --realizations 4 \
        --seed 2015 --format npy > "$WORK/m$n.npy" 2>/dev/null
    echo "$n $((4 * root + 16))" >> "$WORK/sizes"
done
"$MCVAR" sample --sampler white --n 16384 --dim 2 --realizations 1 --seed 2015 --format npy > "$WORK/t16384.npy" 2>/dev/null
for r in $(seq "$ROUNDS"); do
    echo "peers: round $r of $ROUNDS" >&2
    while read -r n l; do
        both "$r" "\"\$TIMES\" sphere \"\$WORK/s$n.npy\" $l \"\$WORK/o$n\"" \
            "\"\$VENV/bin/python\" benches/peers/peers.py sphere \"\$WORK/s$n.npy\" $l \"\$WORK/o$n\"" |
            while read -r name secs err _; do echo "sphere $n $l $name $secs $err"; done
    done < "$WORK/sizes"
    both "$r" "\"\$TIMES\" torus \"\$WORK/t16384.npy\" 128 \"\$WORK/t16384\"" \
        "\"\$VENV/bin/python\" benches/peers/peers.py torus \"\$WORK/t16384.npy\" 128 \"\$WORK/t16384\"" |
        while read -r name secs err _; do echo "torus 16384 128 $name $secs $err"; done
    while read -r n l; do
        [ "$n" -ge 16384 ] || continue
        both "$r" "\"\$TIMES\" sphere-mean \"\$WORK/m$n.npy\" $l \"\$WORK/m$n\"" \
            "OMP_NUM_THREADS=2 \"\$VENV/bin/python\" benches/peers/peers.py sphere-threads \"\$WORK/m$n.npy\" $l \"\$WORK/m$n\"" |
            while read -r name secs _; do echo "threads $n $l $name $secs -"; done
    done < "$WORK/sizes"
done > "$WORK/raw.txt"
# Per row (first appearance order), the fastest round; errors are the same in every round.
awk '{ key = $1 " " $2 " " $4
       if (!(key in t)) { order[++nk] = key; line[key] = $0; t[key] = $5 }
       else if ($5 + 0 < t[key] + 0) t[key] = $5 }
     END { for (i = 1; i <= nk; i++) { split(line[order[i]], f, " "); print f[1], f[2], f[3], f[4], t[order[i]], f[6] } }' \
    "$WORK/raw.txt" > "$WORK/best.txt"
printf "%-8s %-6s %-5s %-22s %12s %12s\n" domain N L/K estimator seconds max-rel-err
awk '$1 != "threads" { printf "%-8s %-6s %-5s %-22s %12s %12s\n", $1, $2, $3, $4, $5, $6 }' "$WORK/best.txt"
# Equal accuracy: for each ducc0 tolerance, mcvar's fastest fast spectrum whose
# measured error is no larger than ducc0's there.
echo "# equal accuracy on the sphere: per ducc0 row, mcvar's fastest fast row with max-rel-err <= ducc0's"
awk '$1 == "sphere" && $4 ~ /^mcvar-fast/ { t[$2, ++k[$2]] = $5; e[$2, k[$2]] = $6; nm[$2, k[$2]] = $4 }
     $1 == "sphere" && $4 ~ /^ducc0/ { d[++nd] = $0 }
     END { for (i = 1; i <= nd; i++) {
             split(d[i], f, " "); best = ""; bt = 1e300
             for (j = 1; j <= k[f[2]]; j++)
                 if (e[f[2], j] + 0 <= f[6] + 0 && t[f[2], j] + 0 < bt) { bt = t[f[2], j]; best = nm[f[2], j] }
             if (best == "") printf "sphere   %-6s %-22s err %s: no mcvar row as accurate\n", f[2], f[4], f[6]
             else printf "sphere   %-6s %-22s err %s: %s %.6f s, mcvar/ducc0 = %.2f\n", f[2], f[4], f[6], best, bt, bt / f[5] } }' \
    "$WORK/best.txt"
echo "# threads: seconds per spectrum on the sphere at 1e-10; mcvar: the mean of 4 realizations (realizations in parallel,"
echo "# one spectrum per thread); ducc0: one transform (its own parallel loops)"
awk '$1 == "threads" { printf "%-8s %-6s %-5s %-38s %12s\n", "sphere", $2, $3, $4, $5 }' "$WORK/best.txt"
