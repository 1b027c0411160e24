#!/usr/bin/env bash
# The server's link estimate and adaptation across real shaped links
# (tests/net/shaped-link.sh): a real server in one network namespace, a real
# client (obscura-cli's stream bench) in another, tc tbf for the rate, an
# nftables rule for loss, a delay relay for the round trip.
#
#   shaped_link_test.sh OBSCURA_SERVER OBSCURA_CLI
#
# Checks, for each link: the bench finishes (frames keep coming, through
# loss too); the server's round-trip estimate is the link's; its delivery
# rate is near the link's rate (tbf's burst lets small frames through faster:
# a frame of F bytes passes B of them in the burst, so its transit gives up to
# F / (F - B) times the rate: 1.9x for the 9.4 KB frames of level 5 on
# 2 Mbit/s with B = 4500; measured 1.1x to 1.8x); and on links too slow for the frames the
# adaptation lowered the level, while on a fast one it kept level 0.
# Exit 77 (skipped, with the reason) where namespaces cannot be made.
set -euo pipefail
server="$1" cli="$2"
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT

failures=0
check() {  # check NAME VALUE LO HI
    if awk -v v="$2" -v lo="$3" -v hi="$4" 'BEGIN { exit !(v >= lo && v <= hi) }'; then
        echo "ok: $1 = $2 (in $3..$4)"
    else
        echo "FAIL: $1 = $2, expected $3..$4"
        failures=$((failures + 1))
    fi
}
field() { sed -n "s/.*[ ]$1=\([^ ]*\).*/\1/p" <<<"$2" | tail -1; }

# run NAME RATE_MBIT RTT_MS LOSS_PCT ENCODING -> the bench's output in $out/NAME
# Emission-absorption: the cheapest method, so that on a slow CI machine the
# render is still not most of the latency and the link's share is seen.
run() {
    local name="$1" rate="$2" rtt="$3" loss="$4" encoding="$5"
    set +e
    "$here/shaped-link.sh" --rate-mbit "$rate" --rtt-ms "$rtt" --loss-pct "$loss" \
        --server "exec '$server' --host 0.0.0.0 --port \$OBSCURA_PORT --log-level warn" \
        -- bash -c "exec '$cli' --url \$SHAPED_URL --reference-url \$DIRECT_URL --bench \
            --encoding $encoding --viewport 1070x859 --jpeg-quality 80 --frames 16 \
            --method emission-absorption \
            --frame-timeout 60" >"$out/$name" 2>&1
    local status=$?
    set -e
    if [ "$status" -eq 77 ]; then
        cat "$out/$name" >&2
        exit 77
    fi
    echo "== $name: ${rate} Mbit/s, ${rtt} ms, ${loss} % loss, $encoding (exit $status)"
    grep -E "^(link|stream) " "$out/$name" || tail -5 "$out/$name"
    if [ "$status" -ne 0 ]; then
        echo "FAIL: $name: the bench did not finish"
        failures=$((failures + 1))
    fi
}

run slow 2 80 0 jpeg
link="$(grep '^link ' "$out/slow" || true)"
check "slow: rtt_min_ms" "$(field rtt_min_ms "$link")" 70 160
check "slow: delivery_kbps" "$(field delivery_kbps "$link")" 1000 4500
check "slow: level" "$(field level "$link")" 2 7

run lossy 10 40 1 jpeg
link="$(grep '^link ' "$out/lossy" || true)"
check "lossy: rtt_min_ms" "$(field rtt_min_ms "$link")" 35 100
check "lossy: delivery_kbps" "$(field delivery_kbps "$link")" 3000 13000

run fast 1000 2 0 jpeg
link="$(grep '^link ' "$out/fast" || true)"
check "fast: rtt_min_ms" "$(field rtt_min_ms "$link")" 0 40
check "fast: level" "$(field level "$link")" 0 0

[ "$failures" -eq 0 ] || { echo "$failures checks failed"; exit 1; }
echo "all shaped-link checks passed"
