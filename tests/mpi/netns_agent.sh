#!/usr/bin/env bash
# Open MPI's remote launcher (plm_rsh_agent) for hosts that are network
# namespaces of this machine: called as `netns_agent.sh HOST COMMAND...`
# where ssh would be, it runs COMMAND in the namespace named by
# $CHUTE_NETNS_FOR_<HOST, dots as underscores>, under a hostname of HOST
# of its own (a UTS namespace), so that Open MPI sees a host apart.
set -euo pipefail
host=$1
shift
var="CHUTE_NETNS_FOR_${host//./_}"
ns=${!var:?"netns_agent.sh: no namespace for host $host (set $var)"}
exec ip netns exec "$ns" unshare --uts /bin/sh -c "hostname '$host' && $*"
