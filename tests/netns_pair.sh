# Sourced by the tests that simulate a second host (curve_auth_netns.sh,
# mpi/two_hosts_netns.sh): a network namespace joined to this machine by a
# veth pair on a private /30, so that test traffic goes only to loopback or
# to that namespace.
#   netns_pair_make NS HOST_IF NS_IF HOST_ADDR NS_ADDR ERRFILE
# makes it (the namespace's errors in ERRFILE: a caller that cannot make one
# skips); netns_pair_remove NS HOST_IF undoes it, killing what runs inside.
netns_pair_make() {
  local ns=$1 host_if=$2 ns_if=$3 host_addr=$4 ns_addr=$5 errors=$6
  ip netns add "$ns" 2> "$errors" || return 1
  ip link add "$host_if" type veth peer name "$ns_if"
  ip link set "$ns_if" netns "$ns"
  ip addr add "$host_addr/30" dev "$host_if"
  ip link set "$host_if" up
  ip netns exec "$ns" ip addr add "$ns_addr/30" dev "$ns_if"
  ip netns exec "$ns" ip link set "$ns_if" up
  ip netns exec "$ns" ip link set lo up
}

netns_pair_remove() {
  local ns=$1 host_if=$2
  ip link del "$host_if" 2> /dev/null || true
  ip netns pids "$ns" 2> /dev/null | xargs -r kill -9 2> /dev/null || true
  ip netns del "$ns" 2> /dev/null || true
}
