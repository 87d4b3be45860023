#!/usr/bin/env bash
# Inject a fault into a running team, for real.
#
#   scripts/inject_fault.sh ROBOT KIND [--ns NAMESPACE] [--netns NAME]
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
#                tests/test_netns_system.py) with its link named eth0 (needs root). With
#                several such namespaces (two teams side by side) it takes the one the
#                robot's member process on this shell's ROS_DOMAIN_ID runs in; --netns NAME
#                names it outright
# A member process is found by its namespace argument (__ns:=[NAMESPACE]/ROBOT) among the
# processes on this shell's ROS_DOMAIN_ID (0 if unset); the sim's
# service is [NAMESPACE]/sim/inject_fault. Restart a killed node with scripts/run_node.sh.
# Example: scripts/inject_fault.sh member_2 freeze
set -euo pipefail
if [[ $# -lt 2 || $1 == -h || $1 == --help ]]; then
  awk 'NR == 1 { next } /^#/ { sub(/^# ?/, ""); print; next } { exit }' "$0"
  [[ $# -ge 1 && ( $1 == -h || $1 == --help ) ]] && exit 0 || exit 2
fi
robot=$1 kind=$2 ns= netns=
shift 2
while [[ $# -gt 0 ]]; do
  case "$1" in
    --ns) ns=${2%/}; shift 2 ;;
    --netns) netns=${2:?--netns needs a name}; shift 2 ;;
    *) echo "inject_fault.sh: unknown option '$1' (see --help)" >&2; exit 2 ;;
  esac
done

# domain_of PID: the ROS_DOMAIN_ID a process runs on (0 if it has none).
domain_of() {
  local line
  line=$(tr '\0' '\n' <"/proc/$1/environ" 2>/dev/null | grep '^ROS_DOMAIN_ID=' || true)
  echo "${line#ROS_DOMAIN_ID=}" | sed 's/^$/0/'
}

# pids_of PATTERN: the processes on our ROS_DOMAIN_ID whose command line matches.
pids_of() {
  local pid
  for pid in $(pgrep -f -- "$1" || true); do
    if [[ $(domain_of "$pid") == "${ROS_DOMAIN_ID:-0}" ]]; then echo "$pid"; fi
  done
}

# pid_of PATTERN WHAT: the one process on our ROS_DOMAIN_ID whose command line matches.
pid_of() {
  local pids
  pids=$(pids_of "$1")
  if [[ -z $pids ]]; then echo "inject_fault.sh: no $2 process is running" >&2; exit 1; fi
  if [[ $(wc -w <<<"$pids") -gt 1 ]]; then
    echo "inject_fault.sh: several $2 processes ($(echo $pids)); give --ns" >&2; exit 1
  fi
  echo "$pids"
}

member_pattern="lib/member_node/member .*__ns:=${ns}/${robot}( |$)"

signal_member() {
  local pid
  pid=$(pid_of "$member_pattern" "member $robot")
  kill "-$1" "$pid"
  echo "sent SIG$1 to $robot (pid $pid)"
}

# netns_of: --netns, else the one network namespace named *-ROBOT, else (several: two teams
# side by side) the one of them the robot's member process on our ROS_DOMAIN_ID runs in.
netns_of() {
  local spaces pid space mine=''
  if [[ -n $netns ]]; then
    if ! ip netns list 2>/dev/null | awk '{ print $1 }' | grep -qxF -- "$netns"; then
      echo "inject_fault.sh: no network namespace named $netns" >&2; exit 1
    fi
    echo "$netns"; return
  fi
  spaces=$(ip netns list 2>/dev/null | awk '{ print $1 }' | grep -E -- "-${robot}\$" || true)
  if [[ -z $spaces ]]; then
    echo "inject_fault.sh: no network namespace named *-$robot (see --help)" >&2; exit 1
  fi
  if [[ $(wc -w <<<"$spaces") -eq 1 ]]; then echo "$spaces"; return; fi
  for pid in $(pids_of "$member_pattern"); do
    # ip netns identify: the named namespace(s) the process's network namespace is
    for space in $(ip netns identify "$pid" 2>/dev/null || true); do
      if grep -qxF -- "$space" <<<"$spaces" && ! grep -qxF -- "$space" <<<"$mine"; then
        mine+="$space"$'\n'
      fi
    done
  done
  if [[ $(wc -w <<<"$mine") -eq 1 ]]; then echo "${mine%$'\n'}"; return; fi
  echo "inject_fault.sh: several network namespaces for $robot: $(echo $spaces); the member" \
    "$robot on ROS_DOMAIN_ID=${ROS_DOMAIN_ID:-0} runs in $(wc -w <<<"$mine") of them;" \
    "give --netns NAME" >&2
  exit 1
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
