#!/usr/bin/env bash
# Authentication across hosts, with the second host simulated: a network
# namespace made here, joined to this machine by a veth pair on a private
# /30, so that test traffic goes only to loopback or to that namespace.
# - chuted refuses to bind beyond loopback without keys (names what to give);
# - with --insecure-no-auth it serves, and logs a warning at start;
# - with CURVE: a client in the namespace with an allowed key lists, starts
#   and records (the stream is authenticated too); an unknown key and no key
#   get nothing (exit 3) and the server logs the refused key; Shutdown from
#   an allowed key that is not an administrator's is refused (exit 1), from
#   an administrator's it stops the server (exit 0).
# Needs root and iproute2; skipped (exit 77) where a namespace cannot be made.
# Arguments: build dir.
set -euo pipefail
build=$(cd "$1" && pwd)
fail() { echo "FAIL: $*" >&2; exit 1; }
skip() { echo "SKIP: $*"; exit 77; }
[[ $(id -u) -eq 0 ]] || skip "needs root to make a network namespace"
command -v ip > /dev/null || skip "no ip (iproute2)"
ns="chute-auth-$$"
host_if="cha$$"
ns_if="chb$$"
net=$((10 + $$ % 240))
addr="10.231.$net.1"
tmp=$(mktemp -d)
source "$(dirname "$0")/netns_pair.sh"
cleanup() {
  [[ -n "${pid:-}" ]] && kill -9 "$pid" 2> /dev/null
  netns_pair_remove "$ns" "$host_if"
  rm -rf "$tmp"
}
trap cleanup EXIT
netns_pair_make "$ns" "$host_if" "$ns_if" "$addr" "10.231.$net.2" "$tmp/netns.err" ||
  skip "cannot make a network namespace: $(cat "$tmp/netns.err")"

chuted="$build/server/chuted"
chutectl="$build/client/chutectl"
port=$((20000 + (RANDOM % 6000) * 2))  # below the ephemeral range (32768-), where "any free port" binds land
endpoints=(--commands "tcp://$addr:$port" --stream "tcp://$addr:$((port + 1))")
remote() { ip netns exec "$ns" "$chutectl" "${endpoints[@]}" --timeout 3 "$@"; }
wait_up() {
  for _ in $(seq 50); do
    remote --quiet "$@" list > /dev/null 2>&1 && return 0
    sleep 0.2
  done
  return 1
}

# 1. Beyond loopback without keys: refused, saying what to give.
if "$chuted" "${endpoints[@]}" --run-dir "$tmp/runs" 2> "$tmp/refused.log"; then
  fail "chuted bound $addr without authentication and without --insecure-no-auth"
fi
grep -q -- "--curve-key" "$tmp/refused.log" && grep -q -- "--insecure-no-auth" "$tmp/refused.log" \
  || fail "the refusal does not say what to give: $(cat "$tmp/refused.log")"

# 2. --insecure-no-auth: served, with a warning at start.
"$chuted" "${endpoints[@]}" --run-dir "$tmp/runs" --insecure-no-auth 2> "$tmp/insecure.log" &
pid=$!
wait_up || fail "the insecure server does not answer from the namespace"
grep -q "warn: --insecure-no-auth" "$tmp/insecure.log" || fail "no warning at start: $(cat "$tmp/insecure.log")"
kill -TERM "$pid"
wait "$pid" || fail "the insecure server did not exit cleanly"
pid=

# 3. CURVE with an allow-list and an administrator.
for who in server alice mallory admin; do "$chutectl" --quiet keygen "$tmp/$who.key"; done
cp "$tmp/alice.key.pub" "$tmp/allowed"
cp "$tmp/admin.key.pub" "$tmp/admins"
"$chuted" "${endpoints[@]}" --run-dir "$tmp/runs" --curve-key "$tmp/server.key" --curve-allow "$tmp/allowed" \
  --admin-keys "$tmp/admins" 2> "$tmp/curve.log" &
pid=$!
alice=(--server-key "$tmp/server.key.pub" --client-key "$tmp/alice.key")
wait_up "${alice[@]}" || fail "alice (allowed) gets no answer: $(cat "$tmp/curve.log")"

set +e
remote --server-key "$tmp/server.key.pub" --client-key "$tmp/mallory.key" list > /dev/null 2> "$tmp/mallory.err"
mallory=$?
remote list > /dev/null 2> "$tmp/nokey.err"
nokey=$?
set -e
[[ $mallory -eq 3 ]] || fail "an unknown key got exit $mallory, not 3 (unanswered): $(cat "$tmp/mallory.err")"
[[ $nokey -eq 3 ]] || fail "a client without a key got exit $nokey, not 3: $(cat "$tmp/nokey.err")"
mallory_key=$(awk '/^public/ {print $3}' "$tmp/mallory.key.pub")
grep -qF "its key $mallory_key is not allowed" "$tmp/curve.log" || fail "the refused key is not logged"

echo '{"pile_count": 200, "length_x": 6, "length_y": 6, "trace_interval": 20}' > "$tmp/scene.json"
run=$(remote "${alice[@]}" start --scene "$tmp/scene.json" --time 0.3) || fail "alice cannot start a run"
remote "${alice[@]}" record "$run" -o "$tmp/alice.h5" || fail "alice cannot record $run"
"$chutectl" inspect "$tmp/alice.h5" | grep -Eq "trace samples: +[1-9]" || fail "alice's recording has no traces"

set +e
remote "${alice[@]}" shutdown 2> "$tmp/alice-shutdown.err"
alice_shutdown=$?
set -e
[[ $alice_shutdown -eq 1 ]] && grep -q "administrator" "$tmp/alice-shutdown.err" \
  || fail "alice's Shutdown: exit $alice_shutdown, $(cat "$tmp/alice-shutdown.err")"
remote --server-key "$tmp/server.key.pub" --client-key "$tmp/admin.key" shutdown || fail "the admin's Shutdown"
wait "$pid" || fail "chuted did not exit cleanly after the admin's Shutdown"
pid=
echo "authentication: refused without keys beyond loopback; --insecure-no-auth warned; over a network" \
  "namespace an allowed key listed, started and recorded $run, an unknown key and no key got nothing," \
  "Shutdown needed the admin key"
