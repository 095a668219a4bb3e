# A lab of hosts on this machine, as shell functions (sourced by scripts/lab.sh and
# tests/system/lab_test.sh; docs/distributed.md, "A lab on one machine").
#
# Every host is a network namespace with one interface, eth0 (10.77.<i>.2/24), a veth to a
# bridge of its own (b<i>, 10.77.<i>.1) in the lab's router namespace. Only those namespaces
# are touched: the machine's own interfaces, routes and firewall are never changed. Multicast
# crosses from one host's segment to the others through grtc-impair-relay in the router
# namespace, which applies the delivering link's delay, jitter, duplication and reordering;
# loss is nftables dropping IP fragments as they arrive at a host (so a large message is lost
# whole when one of its fragments is, as on a real LAN). Where the kernel has netem, netem on
# the router's end of each veth does all five instead and the relay only forwards.
# Impairments apply to what a host receives over its link, once per datagram: a host-to-host
# path sees exactly the figures of the receiver's link.
#
# State of a running lab lives in "$LAB_DIR/lab.env" (for `lab.sh cut|restore RUN_DIR ...`).

LAB_NET_PREFIX=10.77

lab_die() { echo "lab: $*" >&2; return 1; }

# lab_ns HOST: the namespace of a host ("router" for the router).
lab_ns() { echo "grtc-${LAB_ID}-$1"; }

# lab_index HOST: the host's segment number (1-based), from LAB_HOSTS.
lab_index() {
  local i=1 h
  for h in $LAB_HOSTS; do
    [[ $h == "$1" ]] && { echo $i; return 0; }
    i=$((i + 1))
  done
  lab_die "no host '$1' in this lab (hosts: $LAB_HOSTS)"
}

# lab_check_tools: the commands a lab needs, or one line naming what is missing.
lab_check_tools() {
  [[ $(id -u) -eq 0 ]] || { lab_die "needs root (network namespaces)"; return 1; }
  local t
  for t in ip nft; do
    command -v "$t" >/dev/null || { lab_die "'$t' is missing (Debian: iproute2, nftables; scripts/setup.sh)"; return 1; }
  done
}

# lab_pct_to_rule PCT: nftables' numgen bound for a percentage (0.01 % resolution).
lab_pct_bound() { awk -v p="$1" 'BEGIN { printf "%d", p * 100 + 0.5 }'; }

# lab_valid_pct NAME VALUE / lab_valid_ms NAME VALUE: one-line errors for bad figures.
lab_valid_pct() {
  [[ $2 =~ ^[0-9]+(\.[0-9]+)?$ ]] && awk -v p="$2" 'BEGIN { exit !(p <= 100) }' ||
    { lab_die "$1: '$2' is not a percentage in [0, 100]"; return 1; }
}
lab_valid_ms() {
  [[ $2 =~ ^[0-9]+(\.[0-9]+)?$ ]] && awk -v p="$2" 'BEGIN { exit !(p <= 60000) }' ||
    { lab_die "$1: '$2' is not a time in [0, 60000] ms"; return 1; }
}

# lab_netem_available: whether this kernel has the netem qdisc (tried on the router's lo).
lab_netem_available() {
  local ns
  ns=$(lab_ns router)
  if ip netns exec "$ns" tc qdisc add dev lo root netem delay 1ms 2>/dev/null; then
    ip netns exec "$ns" tc qdisc del dev lo root 2>/dev/null
    return 0
  fi
  return 1
}

# lab_up ID DIR "HOSTS" GROUP PORT: namespaces, veths, bridges, routes. Leaves LAB_* set and
# DIR/lab.env written. On failure everything made so far is removed.
lab_up() {
  LAB_ID=$1 LAB_DIR=$2 LAB_HOSTS=$3 LAB_GROUP=$4 LAB_PORT=$5
  local r h i ns
  r=$(lab_ns router)
  mkdir -p "$LAB_DIR"
  cat >"$LAB_DIR/lab.env" <<EOF
LAB_ID=$LAB_ID
LAB_DIR=$LAB_DIR
LAB_HOSTS="$LAB_HOSTS"
LAB_GROUP=$LAB_GROUP
LAB_PORT=$LAB_PORT
EOF
  ip netns add "$r" || { lab_down; return 1; }
  ip -n "$r" link set lo up
  i=1
  for h in $LAB_HOSTS; do
    ns=$(lab_ns "$h")
    # The veth is made inside the router's namespace: its names never meet the machine's.
    ip netns add "$ns" &&
      ip -n "$ns" link set lo up &&
      ip -n "$r" link add "h$i" type veth peer name eth0 netns "$ns" &&
      ip -n "$r" link add "b$i" type bridge mcast_snooping 0 &&
      ip -n "$r" link set "h$i" master "b$i" &&
      ip -n "$r" addr add "$LAB_NET_PREFIX.$i.1/24" dev "b$i" &&
      ip -n "$r" link set "h$i" up &&
      ip -n "$r" link set "b$i" up &&
      ip -n "$ns" addr add "$LAB_NET_PREFIX.$i.2/24" dev eth0 &&
      ip -n "$ns" link set eth0 up &&
      ip -n "$ns" route add 224.0.0.0/4 dev eth0 &&
      ip -n "$ns" route add default via "$LAB_NET_PREFIX.$i.1" ||
      { lab_die "could not make host $h"; lab_down; return 1; }
    # A table of ours in each namespace: loss and cuts are rules in it.
    ip netns exec "$ns" nft -f - <<EOF || { lab_die "nftables failed in $ns"; lab_down; return 1; }
table inet grtc_lab {
  chain in { type filter hook prerouting priority -500; policy accept; }
}
EOF
    i=$((i + 1))
  done
  ip netns exec "$r" nft -f - <<EOF || { lab_die "nftables failed in $r"; lab_down; return 1; }
table inet grtc_lab {
  chain in { type filter hook prerouting priority -500; policy accept; }
}
EOF
  LAB_NETEM=0
  lab_netem_available && LAB_NETEM=1
  echo "LAB_NETEM=$LAB_NETEM" >>"$LAB_DIR/lab.env"
}

# lab_load DIR: the state of a running lab (for cut and restore from another shell).
lab_load() {
  [[ -r $1/lab.env ]] || { lab_die "$1: no lab.env (not the run directory of a running lab)"; return 1; }
  # shellcheck disable=SC1091
  source "$1/lab.env"
  ip netns list | grep -q "^$(lab_ns router)\b" || { lab_die "$1: lab $LAB_ID is not running"; return 1; }
}

# lab_set_link HOST LOSS_PCT DELAY_MS JITTER_MS DUP_PCT REORDER_PCT: the impairments of the
# host's link (what it receives). Writes the relay's segment line to DIR/links/HOST.
lab_set_link() {
  local h=$1 loss=$2 delay=$3 jitter=$4 dup=$5 reorder=$6 i ns
  i=$(lab_index "$h") || return 1
  ns=$(lab_ns "$h")
  mkdir -p "$LAB_DIR/links"
  ip netns exec "$ns" nft flush chain inet grtc_lab in
  if ((LAB_NETEM == 1)); then
    local args=()
    awk -v d="$delay" -v j="$jitter" 'BEGIN { exit !(d > 0 || j > 0) }' && args+=(delay "${delay}ms" "${jitter}ms")
    awk -v p="$loss" 'BEGIN { exit !(p > 0) }' && args+=(loss "${loss}%")
    awk -v p="$dup" 'BEGIN { exit !(p > 0) }' && args+=(duplicate "${dup}%")
    awk -v p="$reorder" 'BEGIN { exit !(p > 0) }' && args+=(reorder "${reorder}%")
    ip netns exec "$(lab_ns router)" tc qdisc del dev "h$i" root 2>/dev/null
    if ((${#args[@]})); then
      ip netns exec "$(lab_ns router)" tc qdisc add dev "h$i" root netem "${args[@]}" ||
        { lab_die "netem on $h's link failed"; return 1; }
    fi
    echo "segment $h b$i" >"$LAB_DIR/links/$h"
  else
    if awk -v p="$loss" 'BEGIN { exit !(p > 0) }'; then
      # Every IP packet (fragment) arriving over the link, before reassembly.
      ip netns exec "$ns" nft add rule inet grtc_lab in iifname eth0 meta l4proto udp \
        numgen random mod 10000 '<' "$(lab_pct_bound "$loss")" counter drop || return 1
    fi
    local d r
    d=$(awk -v p="$dup" 'BEGIN { print p / 100 }')
    r=$(awk -v p="$reorder" 'BEGIN { print p / 100 }')
    echo "segment $h b$i delay_ms=$delay jitter_ms=$jitter dup=$d reorder=$r" >"$LAB_DIR/links/$h"
  fi
  echo "$h loss=$loss% delay=${delay}ms jitter=${jitter}ms dup=$dup% reorder=$reorder%" >"$LAB_DIR/links/$h.desc"
}

# lab_relay_config: the relay's configuration from the links and the pair cuts.
lab_relay_config() {
  local h
  for h in $LAB_HOSTS; do cat "$LAB_DIR/links/$h"; done
  [[ -f $LAB_DIR/pair_cuts ]] && sed 's/^/cut /' "$LAB_DIR/pair_cuts"
  return 0
}

# lab_start_relay BUILD SEED: grtc-impair-relay in the router namespace.
lab_start_relay() {
  lab_relay_config >"$LAB_DIR/relay.conf"
  ip netns exec "$(lab_ns router)" "$1"/tools/grtc-impair-relay --config "$LAB_DIR/relay.conf" \
    --group "$LAB_GROUP" --port "$LAB_PORT" --seed "$2" 2>"$LAB_DIR/relay.log" &
  LAB_RELAY_PID=$!
  echo "LAB_RELAY_PID=$LAB_RELAY_PID" >>"$LAB_DIR/lab.env"
  LAB_PIDS+=("$LAB_RELAY_PID")
}

lab_reload_relay() {
  lab_relay_config >"$LAB_DIR/relay.conf"
  kill -HUP "$LAB_RELAY_PID" 2>/dev/null || { lab_die "the relay (pid $LAB_RELAY_PID) is not running"; return 1; }
}

# lab_run HOST LOG CMD...: a process on a host, in the background (pid appended to LAB_PIDS).
lab_run() {
  local h=$1 log=$2
  shift 2
  ip netns exec "$(lab_ns "$h")" "$@" 2>"$log" &
  LAB_PIDS+=($!)
  LAB_LAST_PID=$!
}

# lab_cut HOST [OTHER]: HOST's link silent both ways; with OTHER, only between the two.
lab_cut() {
  if [[ -n ${2:-} ]]; then
    lab_index "$1" >/dev/null && lab_index "$2" >/dev/null || return 1
    echo "$1 $2" >>"$LAB_DIR/pair_cuts"
    lab_reload_relay
    echo "lab: cut $1 <-> $2 ($(date -u +%H:%M:%S.%N | cut -c1-12))" >>"$LAB_DIR/events.log"
    return
  fi
  local i
  i=$(lab_index "$1") || return 1
  ip netns exec "$(lab_ns "$1")" nft insert rule inet grtc_lab in iifname eth0 counter drop comment '"cut"' &&
    ip netns exec "$(lab_ns router)" nft add rule inet grtc_lab in iifname "b$i" counter drop comment "\"cut $1\"" ||
    return 1
  echo "lab: cut $1 ($(date -u +%H:%M:%S.%N | cut -c1-12))" >>"$LAB_DIR/events.log"
}

# lab_restore HOST [OTHER]: undoes lab_cut.
lab_restore() {
  if [[ -n ${2:-} ]]; then
    [[ -f $LAB_DIR/pair_cuts ]] && sed -i "/^$1 $2\$/d; /^$2 $1\$/d" "$LAB_DIR/pair_cuts"
    lab_reload_relay
    echo "lab: restored $1 <-> $2 ($(date -u +%H:%M:%S.%N | cut -c1-12))" >>"$LAB_DIR/events.log"
    return
  fi
  local i handle
  i=$(lab_index "$1") || return 1
  for handle in $(ip netns exec "$(lab_ns "$1")" nft -a list chain inet grtc_lab in | grep 'comment "cut"' | sed 's/.*handle //'); do
    ip netns exec "$(lab_ns "$1")" nft delete rule inet grtc_lab in handle "$handle"
  done
  for handle in $(ip netns exec "$(lab_ns router)" nft -a list chain inet grtc_lab in | grep "comment \"cut $1\"" | sed 's/.*handle //'); do
    ip netns exec "$(lab_ns router)" nft delete rule inet grtc_lab in handle "$handle"
  done
  echo "lab: restored $1 ($(date -u +%H:%M:%S.%N | cut -c1-12))" >>"$LAB_DIR/events.log"
}

# lab_loss_counts: per host, the packets its loss rule dropped ("HOST N" lines).
lab_loss_counts() {
  local h n
  for h in $LAB_HOSTS; do
    n=$(ip netns exec "$(lab_ns "$h")" nft list chain inet grtc_lab in 2>/dev/null |
      grep 'numgen' | grep -o 'packets [0-9]*' | awk '{s += $2} END {print s + 0}')
    echo "$h $n"
  done
}

# lab_down: stops every process of the lab (TERM, then KILL after 5 s) and removes its
# namespaces. Safe to call more than once and on a half-made lab.
lab_down() {
  [[ -n ${LAB_ID:-} ]] || return 0
  local pid h ns t
  for pid in "${LAB_PIDS[@]}"; do kill -TERM "$pid" 2>/dev/null; done
  for ((t = 0; t < 50; t++)); do
    local any=0
    for pid in "${LAB_PIDS[@]}"; do kill -0 "$pid" 2>/dev/null && any=1; done
    ((any == 0)) && break
    sleep 0.1
  done
  for pid in "${LAB_PIDS[@]}"; do kill -KILL "$pid" 2>/dev/null; done
  for pid in "${LAB_PIDS[@]}"; do wait "$pid" 2>/dev/null; done
  LAB_PIDS=()
  if [[ -d ${LAB_DIR:-} ]] && ip netns list | grep -q "^$(lab_ns router)\b"; then
    lab_loss_counts >"$LAB_DIR/loss_counts.txt" 2>/dev/null
  fi
  for h in router $LAB_HOSTS; do
    ns=$(lab_ns "$h")
    ip netns list | grep -q "^$ns\b" || continue
    # Anything still inside (a process not started through lab_run) ends with the namespace.
    for pid in $(ip netns pids "$ns" 2>/dev/null); do kill -KILL "$pid" 2>/dev/null; done
    ip netns del "$ns" 2>/dev/null
  done
  LAB_ID=""
}
