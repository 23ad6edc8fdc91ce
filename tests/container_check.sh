#!/usr/bin/env bash
# The Containerfile builds and its image runs chuted: docker build from
# this checkout (the build stage runs the project's own set-up and makes
# the .deb, the runtime stage installs it), then the image's chuted, run as
# its unprivileged user on this machine's loopback, takes a run from
# chutectl and finishes it; `docker stop` ends it cleanly.
#
# Needs a running Docker daemon and the Debian archive; the debian:12 base
# is imported from deploy/debian12-rootfs.sh when no registry provides it.
# A full build takes about as long as ./deploy/build.sh, so it is not in the
# default suite: ctest -L container. Arguments: source dir, build dir (for
# chutectl).
set -euo pipefail
src=$(cd "$1" && pwd)
build=$(cd "$2" && pwd)
fail() { echo "FAIL: $*" >&2; exit 1; }
docker info > /dev/null 2>&1 || fail "no Docker daemon answers (start dockerd)"
if ! docker image inspect debian:12 > /dev/null 2>&1; then
  rootfs=$("$src/deploy/debian12-rootfs.sh") || fail "no Debian 12 root file system to import"
  docker import "$rootfs" debian:12 > /dev/null || fail "docker import of $rootfs"
fi
tag=chute-flow-check
log=$(mktemp)
name="chute-check-$$"
trap 'docker rm -f "$name" > /dev/null 2>&1 || true; rm -f "$log"' EXIT
start=$(date +%s)
docker build --network host -f "$src/deploy/Containerfile" -t "$tag" "$src" > "$log" 2>&1 \
  || { tail -30 "$log"; fail "docker build"; }
built=$(($(date +%s) - start))
port=$((20000 + (RANDOM % 6000) * 2))  # below the ephemeral range (32768-), where "any free port" binds land
# Host networking (this machine's daemon may have no bridge): loopback ports of its own.
docker run -d --name "$name" --network host "$tag" chuted --config /etc/chute/chuted.conf \
  --commands "tcp://127.0.0.1:$port" --stream "tcp://127.0.0.1:$((port + 1))" --run-dir /var/lib/chute/runs \
  > /dev/null || fail "docker run"
[[ $(docker exec "$name" id -un) == chute ]] || fail "chuted does not run as the image's user chute"
ctl() { "$build/client/chutectl" --commands "tcp://127.0.0.1:$port" --stream "tcp://127.0.0.1:$((port + 1))" "$@"; }
for _ in $(seq 50); do
  ctl --timeout 1 --quiet list > /dev/null 2>&1 && break
  sleep 0.2
done
scene=$(mktemp --suffix=.json)
echo '{"pile_count": 200, "length_x": 6, "length_y": 6}' > "$scene"
run=$(ctl start --scene "$scene" --time 0.5) || { docker logs "$name"; fail "chutectl start"; }
rm -f "$scene"
for _ in $(seq 300); do
  ctl list | grep -q "^$run  FINISHED" && break
  sleep 0.2
done
ctl list | grep -q "^$run  FINISHED" || { docker logs "$name"; fail "the run did not finish in the container"; }
docker stop -t 30 "$name" > /dev/null
status=$(docker inspect -f '{{.State.ExitCode}}' "$name")
[[ "$status" == 0 ]] || { docker logs "$name"; fail "chuted exited $status on docker stop"; }
size=$(docker image inspect -f '{{.Size}}' "$tag")
echo "container: built in ${built} s, image $((size / 1000000)) MB; chuted ran as user chute, finished $run, exited 0 on docker stop"
