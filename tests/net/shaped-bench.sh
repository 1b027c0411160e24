#!/usr/bin/env bash
# The stream bench (obscura-cli --bench --encoding) across shaped links, one
# line per encoding and link, for docs/streaming.md:
#   tests/net/shaped-bench.sh build/bin [FRAMES] [VIEWPORT]
# Environment: LINKS ("RATE RTT LOSS" per line), ENCODINGS, SERVER_ARGS
# (e.g. "--data ../shared/data --config off.json"), BENCH_ARGS (e.g.
# "--dataset NAME").
set -euo pipefail
bin="$(cd "$1" && pwd)" frames="${2:-30}" viewport="${3:-1070x859}"
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
links="${LINKS:-10 40 0
2 80 0
50 20 0
10 40 1}"
while read -r rate rtt loss; do
    for encoding in ${ENCODINGS:-jpeg h264}; do
        line=$("$here/shaped-link.sh" --rate-mbit "$rate" --rtt-ms "$rtt" --loss-pct "$loss" \
            --server "exec '$bin/obscura-server' --host 0.0.0.0 --port \$OBSCURA_PORT --log-level warn ${SERVER_ARGS:-}" \
            -- bash -c "exec '$bin/obscura-cli' --url \$SHAPED_URL --reference-url \$DIRECT_URL \
                --bench --encoding $encoding --viewport $viewport --jpeg-quality 80 \
                --frames $frames ${BENCH_ARGS:-}" </dev/null 2>&1 | grep -E "^(stream|link) " | tr '\n' ' ')
        echo "rate_mbit=$rate rtt_ms=$rtt loss_pct=$loss $line"
    done
done <<<"$links"
