#!/usr/bin/env bash
# Verify that capsim-fluid and capsim-shell, each in its own network namespace behind a veth pair, serve a `capsim run` in the root namespace over TCP: the fluid with CURVE (anonymous clients get no service), the shell with --insecure (a Shutdown from the network is UNAUTHORIZED).
#
# Needs root (CAP_SYS_ADMIN + CAP_NET_ADMIN) for `ip netns`; exits 77 (CTest: skipped) with a
# message where namespaces or veth pairs cannot be created. Only addresses this script creates
# are contacted: 10.213.X.1/30 (root side) <-> 10.213.X.2/30 (inside the namespace).
# Everything it creates is removed on exit, success or not; every command is time-bounded.
#
# Environment: CAPSIM_BIN_DIR (capsim, capsim-fluid, capsim-shell), CAPSIM_SOURCE_DIR (optional),
# PYTHON (default /usr/bin/python3, with python3-zmq and python3-protobuf).
set -u -o pipefail

BIN=${CAPSIM_BIN_DIR:?set CAPSIM_BIN_DIR to the build tree bin/ folder}
SRC=${CAPSIM_SOURCE_DIR:-$(cd "$(dirname "$0")/../.." && pwd)}
PY=${PYTHON:-/usr/bin/python3}
CLIENT="$SRC/tests/python/capsim_client.py"
T=10   # seconds allowed for any single administrative command

NSF=capsim-f-$$
NSS=capsim-s-$$
VF=vcf$$h; VFN=vcf$$n   # veth names: at most 15 characters
VS=vcs$$h; VSN=vcs$$n
WORK=$(mktemp -d /tmp/capsim_netns.XXXXXX)
PIDS=()
CREATED_NS=()
CREATED_LINKS=()

log() { echo "netns_test: $*"; }

cleanup() {
  local rc=$?
  trap - EXIT INT TERM
  for p in "${PIDS[@]}"; do kill -TERM "$p" 2>/dev/null; done
  for p in "${PIDS[@]}"; do
    for _ in 1 2 3 4 5 6 7 8 9 10; do kill -0 "$p" 2>/dev/null || break; sleep 0.2; done
    kill -KILL "$p" 2>/dev/null
    wait "$p" 2>/dev/null
  done
  for ns in "${CREATED_NS[@]}"; do
    # anything still running inside our own namespaces was started by this script
    for p in $(timeout $T ip netns pids "$ns" 2>/dev/null); do kill -KILL "$p" 2>/dev/null; done
    timeout $T ip netns delete "$ns" 2>/dev/null
  done
  for l in "${CREATED_LINKS[@]}"; do timeout $T ip link delete "$l" 2>/dev/null; done
  if [ "$rc" -ne 0 ] && [ "$rc" -ne 77 ]; then
    for f in "$WORK"/*.log "$WORK"/out/capsim.log; do
      [ -f "$f" ] && { echo "---- $f"; tail -n 40 "$f"; }
    done
  fi
  rm -rf "$WORK"
  exit "$rc"
}
trap cleanup EXIT
trap 'exit 130' INT
trap 'exit 143' TERM

skip() { log "SKIP: $*"; exit 77; }
fail() { log "FAIL: $*"; exit 1; }

command -v ip >/dev/null 2>&1 || skip "the 'ip' tool (iproute2) is not installed"
for exe in capsim capsim-fluid capsim-shell; do
  [ -x "$BIN/$exe" ] || fail "$BIN/$exe not found (build it first)"
done

# ---- namespaces and veth pairs ---------------------------------------------------------------
# Namespaces left behind by an earlier run of this script that was SIGKILLed (its PID is in
# the name and no longer alive) are removed first; their veth pairs go with them.
reap_stale() {
  local ns pid p
  for ns in $(timeout $T ip netns list 2>/dev/null | awk '{print $1}' | grep -E '^capsim-[fs]-[0-9]+$'); do
    pid=${ns##*-}
    [ "$pid" = "$$" ] && continue
    # still running (a zombie has an empty cmdline and counts as gone)
    grep -qs netns_test "/proc/$pid/cmdline" && continue
    for p in $(timeout $T ip netns pids "$ns" 2>/dev/null); do kill -KILL "$p" 2>/dev/null; done
    timeout $T ip netns delete "$ns" 2>/dev/null && log "removed stale namespace $ns"
  done
}
reap_stale
if ! timeout $T ip netns add "$NSF" 2>"$WORK/netns.err"; then
  skip "cannot create a network namespace ($(tr '\n' ' ' <"$WORK/netns.err")); run as root or with CAP_SYS_ADMIN to enable this test"
fi
CREATED_NS+=("$NSF")
timeout $T ip netns exec "$NSF" true 2>"$WORK/netns.err" ||
  skip "cannot enter a network namespace ($(tr '\n' ' ' <"$WORK/netns.err"))"
timeout $T ip netns add "$NSS" || fail "ip netns add $NSS"
CREATED_NS+=("$NSS")

# Two unused /30 subnets 10.213.X.0/30 (X from our PID, moved on while taken).
used=$(timeout $T ip -4 -o addr show 2>/dev/null)
X=$(( ($$ % 120) * 2 + 2 ))
for _ in $(seq 1 120); do
  if ! grep -q "10\.213\.$X\.\|10\.213\.$((X + 1))\." <<<"$used"; then break; fi
  X=$(( (X + 2) % 240 + 2 ))
done
XF=$X; XS=$((X + 1))
HF=10.213.$XF.2; HS=10.213.$XS.2

setup_pair() {  # ns host-side-name ns-side-name third-octet
  local ns=$1 h=$2 n=$3 x=$4
  if ! timeout $T ip link add "$h" type veth peer name "$n" 2>"$WORK/veth.err"; then
    skip "cannot create a veth pair ($(tr '\n' ' ' <"$WORK/veth.err"))"
  fi
  CREATED_LINKS+=("$h")
  timeout $T ip link set "$n" netns "$ns" || fail "move $n into $ns"
  timeout $T ip addr add "10.213.$x.1/30" dev "$h" || fail "address on $h"
  timeout $T ip link set "$h" up || fail "$h up"
  timeout $T ip netns exec "$ns" ip addr add "10.213.$x.2/30" dev "$n" || fail "address on $n"
  timeout $T ip netns exec "$ns" ip link set "$n" up || fail "$n up"
  timeout $T ip netns exec "$ns" ip link set lo up || fail "lo up in $ns"
}
setup_pair "$NSF" "$VF" "$VFN" "$XF"
setup_pair "$NSS" "$VS" "$VSN" "$XS"
log "namespaces $NSF ($HF) and $NSS ($HS) ready"

# ---- servers inside the namespaces ------------------------------------------------------------
# A fresh namespace has every port free, so fixed ports cannot collide with anything.
EPF=tcp://$HF:5555
EPS=tcp://$HS:5556

# Without --allow-remote a non-loopback bind must be refused; --allow-remote alone too.
if timeout $T ip netns exec "$NSF" "$BIN/capsim-fluid" --bind "$EPF" >"$WORK/refuse.log" 2>&1; then
  fail "capsim-fluid bound $EPF without --allow-remote"
fi
grep -q "allow-remote" "$WORK/refuse.log" || fail "refusal does not mention --allow-remote: $(cat "$WORK/refuse.log")"
if timeout $T ip netns exec "$NSF" "$BIN/capsim-fluid" --bind "$EPF" --allow-remote >"$WORK/refuse.log" 2>&1; then
  fail "capsim-fluid served $EPF to other hosts without CURVE or --insecure"
fi

KEYS="$WORK/keys"
mkdir -p "$KEYS"
for k in fluid client; do timeout $T "$BIN/capsim" keygen "$KEYS/$k" >/dev/null || fail "capsim keygen $k"; done
cp "$KEYS/client.public" "$KEYS/allow"
timeout -k 15 100 ip netns exec "$NSF" "$BIN/capsim-fluid" --bind "$EPF" --allow-remote --threads 1 \
  --curve-secret "$KEYS/fluid.secret" --curve-allow "$KEYS/allow" >"$WORK/fluid.log" 2>&1 &
PIDS+=($!); PID_F=$!
timeout -k 15 100 ip netns exec "$NSS" "$BIN/capsim-shell" --bind "$EPS" --allow-remote --insecure --threads 1 \
  >"$WORK/shell.log" 2>&1 &
PIDS+=($!); PID_S=$!
CURVE_ARGS=(--curve-server-key "$KEYS/fluid.public" --curve-secret "$KEYS/client.secret")

GEN="$WORK/gen"
wait_ping() {  # endpoint expected-server-name [client options]
  local out ep=$1 name=$2
  shift 2
  for _ in $(seq 1 40); do
    if out=$(timeout 5 "$PY" "$CLIENT" --gen-dir "$GEN" --timeout-ms 500 --endpoint "$ep" "$@" ping 2>&1); then
      grep -q "server: \"$name\"" <<<"$out" || fail "Pong from $ep is not from $name: $out"
      grep -q "protocol_version: 1" <<<"$out" || fail "Pong from $ep lacks protocol_version 1: $out"
      log "$name answers Ping on $ep from the root namespace"
      return 0
    fi
    sleep 0.25
  done
  fail "$name does not answer Ping on $ep: $out"
}
wait_ping "$EPF" capsim-fluid "${CURVE_ARGS[@]}"
wait_ping "$EPS" capsim-shell
# An anonymous client, and one with a key the fluid server does not list, get no service.
timeout $T "$BIN/capsim" keygen "$KEYS/stranger" >/dev/null || fail "capsim keygen stranger"
if timeout 5 "$PY" "$CLIENT" --gen-dir "$GEN" --timeout-ms 1500 --endpoint "$EPF" ping >/dev/null 2>&1; then
  fail "the CURVE fluid server answered an anonymous client"
fi
if timeout 5 "$PY" "$CLIENT" --gen-dir "$GEN" --timeout-ms 1500 --endpoint "$EPF" \
    --curve-server-key "$KEYS/fluid.public" --curve-secret "$KEYS/stranger.secret" ping >/dev/null 2>&1; then
  fail "the CURVE fluid server answered an unknown key"
fi
log "anonymous and unknown-key clients get no service from $EPF"

# ---- a short run in the root namespace --------------------------------------------------------
cat >"$WORK/scene.toml" <<EOF
# written by netns_test.sh
[mesh]
subdivisions = 2

[flow]
kind = "shear"
capillary = 0.5

[time]
integrator = "rk2"
dt = 0.01
t_end = 0.2

[output]
every = 0.1

[solvers]
fluid = "$EPF"
shell = "$EPS"
fluid_public_key = "$KEYS/fluid.public"
client_secret_key = "$KEYS/client.secret"
fluid_model = "free-flow"
wall_physics = "springs"
timeout_s = 10
retries = 2
EOF
start=$(date +%s%N)
# In the background + wait, so that a TERM/INT to this script is handled (cleanup) at once.
timeout 60 "$BIN/capsim" run "$WORK/scene.toml" --out "$WORK/out" --quiet >"$WORK/run.log" 2>&1 &
PID_RUN=$!; PIDS+=("$PID_RUN")
wait "$PID_RUN"; rc=$?
PIDS=("$PID_F" "$PID_S")
[ "$rc" -eq 0 ] || fail "capsim run exited $rc: $(tail -n 20 "$WORK/run.log")"
log "capsim run took $(( ($(date +%s%N) - start) / 1000000 )) ms"

timeout $T "$PY" - "$WORK/out" <<'EOF' || fail "outputs of the run are wrong"
import csv, json, sys, os
out = sys.argv[1]
s = json.load(open(os.path.join(out, "summary.json")))
assert s["status"] == "completed", s
assert abs(s["t"] - 0.2) < 1e-9 and s["steps"] == 20, s
rows = list(csv.DictReader(open(os.path.join(out, "timeseries.csv"))))
assert len(rows) == 3, rows
# the springs on the shell server saw the sheared mesh: positive energy after t = 0
assert float(rows[0]["energy"]) == 0.0 and float(rows[-1]["energy"]) > 0.0, rows
assert abs(float(rows[-1]["volume_error"])) < 1e-6, rows[-1]   # free shear flow is volume-preserving
print("netns_test: completed, %d steps, energy(t=0.2) = %s" % (s["steps"], rows[-1]["energy"]))
EOF

# ---- shutdown ------------------------------------------------------------------------------------
# From the network, only the CURVE-authorised client may stop a server.
out=$(timeout 10 "$PY" "$CLIENT" --gen-dir "$GEN" --endpoint "$EPS" shutdown 2>&1) &&
  fail "the --insecure shell server accepted a Shutdown from a non-loopback peer: $out"
grep -q UNAUTHORIZED <<<"$out" || fail "Shutdown from the network was not UNAUTHORIZED: $out"
wait_ping "$EPS" capsim-shell
timeout 10 "$PY" "$CLIENT" --gen-dir "$GEN" --endpoint "$EPF" "${CURVE_ARGS[@]}" shutdown >/dev/null ||
  fail "Shutdown to $EPF with CURVE"
kill -TERM "$PID_S"
# A server asked to stop must be gone within seconds (its teardown is bounded: docs/errors.md);
# waited for with a deadline so that a hang names the server instead of running into CTest's limit.
wait_exit() {  # pid name
  local p=$1 name=$2
  for _ in $(seq 1 100); do kill -0 "$p" 2>/dev/null || break; sleep 0.2; done
  kill -0 "$p" 2>/dev/null && fail "$name (pid $p) still running 20 s after Shutdown/SIGTERM"
  wait "$p"; rc=$?
  [ "$rc" -eq 0 ] || fail "$name (pid $p) exited $rc after Shutdown/SIGTERM"
}
wait_exit "$PID_F" capsim-fluid
wait_exit "$PID_S" capsim-shell
PIDS=()
log "PASS"
exit 0
