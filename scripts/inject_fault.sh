#!/usr/bin/env bash
# Inject a fault into a running team, for real.
#
#   scripts/inject_fault.sh ROBOT KIND [--ns NAMESPACE]
#
# KIND is one of:
#   kill         SIGKILL the robot's member process
#   freeze/thaw  SIGSTOP / SIGCONT the robot's member process (it hangs, then goes on)
#   drain        the sim empties the robot's battery
#   sensor       the sim makes the robot's camera send noise
#   destroy      the sim destroys the robot (its battery reads present = false)
#   leader-kill  SIGKILL the leader process (ROBOT is ignored; give any name, e.g. -)
#   cut-link / restore-link
#                take the robot's network link down / up: the robot runs in a network
#                namespace whose name ends in -ROBOT (e.g. hrl-1a2b3c-member_2, as
#                hrl_search_tools.netns makes them for scripts/bench.sh faults and
#                tests/test_netns_system.py) with its link named eth0 (needs root)
# A member process is found by its namespace argument (__ns:=[NAMESPACE]/ROBOT) among the
# processes on this shell's ROS_DOMAIN_ID (0 if unset); the sim's
# service is [NAMESPACE]/sim/inject_fault. Restart a killed node with scripts/run_node.sh.
# Example: scripts/inject_fault.sh member_2 freeze
set -euo pipefail
if [[ $# -lt 2 || $1 == -h || $1 == --help ]]; then
  awk 'NR == 1 { next } /^#/ { sub(/^# ?/, ""); print; next } { exit }' "$0"
  [[ $# -ge 1 && ( $1 == -h || $1 == --help ) ]] && exit 0 || exit 2
fi
robot=$1 kind=$2 ns=
shift 2
if [[ ${1:-} == --ns ]]; then ns=${2%/}; fi

# domain_of PID: the ROS_DOMAIN_ID a process runs on (0 if it has none).
domain_of() {
  local line
  line=$(tr '\0' '\n' <"/proc/$1/environ" 2>/dev/null | grep '^ROS_DOMAIN_ID=' || true)
  echo "${line#ROS_DOMAIN_ID=}" | sed 's/^$/0/'
}

# pid_of PATTERN WHAT: the one process on our ROS_DOMAIN_ID whose command line matches.
pid_of() {
  local pids='' pid
  for pid in $(pgrep -f -- "$1" || true); do
    [[ $(domain_of "$pid") == "${ROS_DOMAIN_ID:-0}" ]] && pids+=" $pid"
  done
  if [[ -z $pids ]]; then echo "inject_fault.sh: no $2 process is running" >&2; exit 1; fi
  if [[ $(wc -w <<<"$pids") -gt 1 ]]; then
    echo "inject_fault.sh: several $2 processes ($(echo $pids)); give --ns" >&2; exit 1
  fi
  echo "$pids"
}

signal_member() {
  local pid
  pid=$(pid_of "lib/member_node/member .*__ns:=${ns}/${robot}( |$)" "member $robot")
  kill "-$1" "$pid"
  echo "sent SIG$1 to $robot (pid $pid)"
}

# netns_of: the one network namespace named *-ROBOT.
netns_of() {
  local spaces
  spaces=$(ip netns list 2>/dev/null | awk '{ print $1 }' | grep -E -- "-${robot}\$" || true)
  if [[ -z $spaces ]]; then
    echo "inject_fault.sh: no network namespace named *-$robot (see --help)" >&2; exit 1
  fi
  if [[ $(wc -w <<<"$spaces") -gt 1 ]]; then
    echo "inject_fault.sh: several network namespaces for $robot: $(echo $spaces)" >&2; exit 1
  fi
  echo "$spaces"
}

set_link() {
  local space
  space=$(netns_of)
  ip netns exec "$space" ip link set eth0 "$1"
  # the kernel drops a downed link's routes; DDS discovery multicasts need this one back
  if [[ $1 == up ]]; then ip netns exec "$space" ip route replace 224.0.0.0/4 dev eth0; fi
  echo "link eth0 of $robot (network namespace $space) is $1"
}

case "$kind" in
  kill) signal_member KILL ;;
  freeze) signal_member STOP ;;
  thaw) signal_member CONT ;;
  leader-kill)
    pattern="lib/leader_node/leader( |$)"
    [[ -n $ns ]] && pattern="lib/leader_node/leader .*__ns:=${ns}( |$)"
    pid=$(pid_of "$pattern" leader)
    kill -KILL "$pid"; echo "sent SIGKILL to the leader (pid $pid)" ;;
  cut-link) set_link down ;;
  restore-link) set_link up ;;
  drain | sensor | destroy)
    source "$(dirname "$0")/lib/env.sh"
    exec "$HRL_ROOT/ros_ws/install/hrl_search_tools/lib/hrl_search_tools/inject_fault" \
      "$robot" "$kind" --service "${ns}/sim/inject_fault" ;;
  *) echo "inject_fault.sh: unknown KIND '$kind' (see --help)" >&2; exit 2 ;;
esac
