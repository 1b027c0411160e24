#!/usr/bin/env bash
# Runs a command across a shaped link: the server's side and the client's
# side in two network namespaces joined by a veth pair whose two ends are
# rate-limited by tc tbf (both directions), with random loss from an
# nftables rule on the server's side and the round trip's delay from
# tests/net/delay_relay.py in the client's namespace (this kernel has no
# sch_netem). A second, unshaped veth pair carries what must not be shaped
# (a benchmark's reference frames).
#
#   shaped-link.sh --rate-mbit R --rtt-ms D [--loss-pct L] \
#       --server "CMD" -- CLIENT_CMD...
#
# The server command runs in the server namespace with $OBSCURA_PORT set;
# the client command runs in the client namespace with
#   $SHAPED_URL   ws://127.0.0.1:PORT      (through the relay and the shaped pair)
#   $DIRECT_URL   ws://10.78.X.1:PORT      (the unshaped pair)
# Exit status: the client command's; 77 when namespaces, tbf or nftables are
# unavailable here (ctest reports 77 as skipped, with the reason on stderr).
set -euo pipefail

rate="" rtt="" loss=0 server_cmd=""
while [ $# -gt 0 ]; do
    case "$1" in
        --rate-mbit) rate="$2"; shift 2 ;;
        --rtt-ms) rtt="$2"; shift 2 ;;
        --loss-pct) loss="$2"; shift 2 ;;
        --server) server_cmd="$2"; shift 2 ;;
        --) shift; break ;;
        *) echo "shaped-link: unknown option $1" >&2; exit 2 ;;
    esac
done
if [ -z "$rate" ] || [ -z "$rtt" ] || [ -z "$server_cmd" ] || [ $# -eq 0 ]; then
    echo "usage: shaped-link.sh --rate-mbit R --rtt-ms D [--loss-pct L] --server CMD -- CMD..." >&2
    exit 2
fi
skip() { echo "shaped-link: SKIPPED: $*" >&2; exit 77; }

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
[ "$(id -u)" -eq 0 ] || skip "needs root for network namespaces"
command -v ip >/dev/null || skip "no ip (iproute2)"
command -v tc >/dev/null || skip "no tc (iproute2)"
command -v nft >/dev/null || skip "no nft (nftables)"
command -v python3 >/dev/null || skip "no python3 for the delay relay"

# Unique per run: tests may run in parallel.
id=$(( $$ % 200 + 20 ))
srv="obs-srv-$$" cli="obs-cli-$$"
shaped_srv="10.77.$id.1" shaped_cli="10.77.$id.2"
direct_srv="10.78.$id.1" direct_cli="10.78.$id.2"
port=$(( 20000 + $$ % 20000 ))
relay_port=$(( port + 1 ))
pids=()
cleanup() {
    for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
    wait 2>/dev/null || true
    ip netns del "$srv" 2>/dev/null || true
    ip netns del "$cli" 2>/dev/null || true
}
trap cleanup EXIT

ip netns add "$srv" 2>/dev/null || skip "cannot create network namespaces"
ip netns add "$cli" || skip "cannot create network namespaces"
ip link add "vs$$" type veth peer name "vc$$" || skip "cannot create veth pairs"
ip link add "ds$$" type veth peer name "dc$$" || skip "cannot create veth pairs"
ip link set "vs$$" netns "$srv"; ip link set "ds$$" netns "$srv"
ip link set "vc$$" netns "$cli"; ip link set "dc$$" netns "$cli"
ip -n "$srv" addr add "$shaped_srv/24" dev "vs$$"
ip -n "$cli" addr add "$shaped_cli/24" dev "vc$$"
ip -n "$srv" addr add "$direct_srv/24" dev "ds$$"
ip -n "$cli" addr add "$direct_cli/24" dev "dc$$"
for ns in "$srv" "$cli"; do ip -n "$ns" link set lo up; done
ip -n "$srv" link set "vs$$" up; ip -n "$srv" link set "ds$$" up
ip -n "$cli" link set "vc$$" up; ip -n "$cli" link set "dc$$" up

# The rate, each way. Segmentation offload off, so tbf meets MTU-sized
# packets, not 64 KiB aggregates larger than its bucket.
burst=$(( rate * 1000000 / 8 / 250 ))   # 4 ms of the rate, at least 3 packets
[ "$burst" -ge 4500 ] || burst=4500
for end in "$srv:vs$$" "$cli:vc$$"; do
    ns="${end%%:*}" dev="${end#*:}"
    ip netns exec "$ns" ip link set "$dev" gso_max_size 1514 2>/dev/null || true
    ip netns exec "$ns" tc qdisc add dev "$dev" root tbf rate "${rate}mbit" \
        burst "$burst" latency 200ms || skip "tc tbf is not available"
done
if [ "$loss" != "0" ]; then
    # nftables' numgen picks 1 in 10000 * loss% packets leaving the server.
    per10k=$(python3 -c "print(int(round(float('$loss') * 100)))")
    ip netns exec "$srv" nft add table inet obscura_loss || skip "nftables is not available"
    ip netns exec "$srv" nft add chain inet obscura_loss out \
        '{ type filter hook output priority 0; }'
    ip netns exec "$srv" nft add rule inet obscura_loss out oifname "vs$$" \
        numgen random mod 10000 "<" "$per10k" drop
fi

ip netns exec "$srv" env OBSCURA_PORT="$port" OBSCURA_HOST=0.0.0.0 bash -c "$server_cmd" &
pids+=($!)
one_way=$(python3 -c "print(float('$rtt') / 2)")
ip netns exec "$cli" python3 "$here/delay_relay.py" 127.0.0.1 "$relay_port" \
    "$shaped_srv" "$port" "$one_way" >/dev/null &
pids+=($!)
# Wait for the server's port over the direct pair, then for the relay.
wait_port() {
    for _ in $(seq 1 600); do
        ip netns exec "$cli" bash -c "exec 3<>/dev/tcp/$1/$2" 2>/dev/null && return 0
        sleep 0.1
    done
    echo "shaped-link: nothing listens on $1:$2" >&2
    return 1
}
wait_port "$direct_srv" "$port"
wait_port 127.0.0.1 "$relay_port"
set +e
ip netns exec "$cli" env SHAPED_URL="ws://127.0.0.1:$relay_port" \
    DIRECT_URL="ws://$direct_srv:$port" "$@"
status=$?
set -e
exit "$status"
