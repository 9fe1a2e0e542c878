#!/usr/bin/env bash
# Runs the EdgeFlight stack on one host: simulator, EdgeFlow, controller and a recorder, then a
# ground-station script; stops everything with SIGINT and prints the flight report.
#
#   deploy/launch/stack.sh [--domain N] [--out DIR] [--script FILE.yaml] [--bin DIR] [--sim-config FILE]
#                          [--security PKI_DIR] [--air-cpus LIST|none] [--ground-cpus LIST|none]
#                          [--realtime auto|none]
#
# Logs, the recording (flight.mcap), the report and its plot land in --out (default out/demo; for
# an installed copy ./edgeflight-demo). --bin: the executables (default build/bin; for an installed
# copy, the bin/ folder it was installed with). The recording carries stack.yaml (every process's
# command line) and the flight script as metadata.
# --security PKI_DIR (made by deploy/security/make-pki.sh) runs every process with DDS Security in
# its role: air for the simulator, EdgeFlow and the controller, ground for the console, recorder
# for efctl record (see deploy/security/README.md).
# The air side (simulator, EdgeFlow, controller) shares one core and the ground tools get the
# others (--cpus of each process): a frame then crosses the pipeline without waking an idle core,
# which on a VM costs tens of microseconds per hop. Default: the last CPU this shell may use for
# the air side, the rest for the ground; with one CPU, or with "none", nothing is pinned.
# --realtime auto (default) runs EdgeFlow at SCHED_FIFO 20 and the controller at 30 when this
# shell may (root or CAP_SYS_NICE), so that each stage takes its input the moment it lands
# instead of after the sender has served every other reader; the simulator stays normal.
set -euo pipefail

# DEPLOY: deploy/ of a checkout, or PREFIX/share/edgeflight of an installed package (cmake --install,
# the .deb). A checkout runs build/bin and writes into out/demo; an installed copy runs the
# executables installed beside it (PREFIX/bin) and writes into ./edgeflight-demo.
DEPLOY="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
if [[ -f "$DEPLOY/../edgeflight" && -f "$DEPLOY/../CMakeLists.txt" ]]; then
  ROOT="$(cd "$DEPLOY/.." && pwd)"
  BIN="$ROOT/build/bin"
  OUT="$ROOT/out/demo"
else
  BIN="$(cd "$DEPLOY/../.." && pwd)/bin"
  OUT="$PWD/edgeflight-demo"
fi
DOMAIN="${EF_DOMAIN_ID:-42}"
SCRIPT="$DEPLOY/launch/demo_flight.yaml"
SIM_CONFIG="$DEPLOY/config/sim_default.yaml"
SECURITY=""
AIR_CPUS="default"
GROUND_CPUS="default"
REALTIME="auto"

while [[ $# -gt 0 ]]; do
  case "$1" in
    --domain) DOMAIN="$2"; shift 2 ;;
    --out) OUT="$2"; shift 2 ;;
    --script) SCRIPT="$2"; shift 2 ;;
    --bin) BIN="$2"; shift 2 ;;
    --sim-config) SIM_CONFIG="$2"; shift 2 ;;
    --security) SECURITY="$2"; shift 2 ;;
    --air-cpus) AIR_CPUS="$2"; shift 2 ;;
    --ground-cpus) GROUND_CPUS="$2"; shift 2 ;;
    --realtime) REALTIME="$2"; shift 2 ;;
    -h|--help) sed -n '2,/^set -euo/{/^#/p}' "$0"; exit 0 ;;
    *) echo "stack.sh: unknown option '$1'" >&2; exit 2 ;;
  esac
done

for exe in hw_bridge edgeflow_service controller_service ground_console efctl; do
  [[ -x "$BIN/$exe" ]] || { echo "stack.sh: $BIN/$exe not built (run ./edgeflight build)" >&2; exit 1; }
done
[[ -f "$SCRIPT" ]] || { echo "stack.sh: script '$SCRIPT' not found" >&2; exit 1; }
if [[ -n "$SECURITY" ]]; then
  for role in air ground recorder; do
    [[ -d "$SECURITY/$role" ]] || { echo "stack.sh: no '$role' identity in '$SECURITY' (make one with deploy/security/make-pki.sh $SECURITY)" >&2; exit 1; }
  done
fi

# The CPUs this shell may use, one per word ("0-2,5" -> "0 1 2 5").
allowed_cpus() {
  local list item
  list="$(awk '/^Cpus_allowed_list:/ {print $2}' /proc/self/status)"
  for item in ${list//,/ }; do
    if [[ "$item" == *-* ]]; then seq "${item%-*}" "${item#*-}"; else echo "$item"; fi
  done | tr '\n' ' '
}
read -r -a CPUS <<< "$(allowed_cpus)"
if (( ${#CPUS[@]} >= 2 )); then
  LAST=$(( ${#CPUS[@]} - 1 ))
  [[ "$AIR_CPUS" == default ]] && AIR_CPUS="${CPUS[$LAST]}"
  if [[ "$GROUND_CPUS" == default ]]; then GROUND_CPUS="$(IFS=,; echo "${CPUS[*]:0:$LAST}")"; fi
fi
[[ "$AIR_CPUS" == default || "$AIR_CPUS" == none ]] && AIR_CPUS=""
[[ "$GROUND_CPUS" == default || "$GROUND_CPUS" == none ]] && GROUND_CPUS=""
case "$REALTIME" in
  auto) if chrt -f 1 true 2>/dev/null; then REALTIME=on; else REALTIME=off; fi ;;
  none) REALTIME=off ;;
  *) echo "stack.sh: --realtime takes auto or none, not '$REALTIME'" >&2; exit 2 ;;
esac
EF_RT=() CTL_RT=()
if [[ "$REALTIME" == on ]]; then EF_RT=(--rt-priority 20) CTL_RT=(--rt-priority 30); fi

echo "stack: executables from $BIN"
mkdir -p "$OUT"
rm -f "$OUT/flight.mcap"
export SKIP_DEFAULT_XML_FILE=1
COMMON=(--domain "$DOMAIN")
PIDS=()

# Each process's --security option for its role (none when the stack is not secured).
AIR=() GROUND=() RECORDER=()
if [[ -n "$SECURITY" ]]; then
  AIR=(--security "$SECURITY/air") GROUND=(--security "$SECURITY/ground") RECORDER=(--security "$SECURITY/recorder")
fi
if [[ -n "$AIR_CPUS" ]]; then AIR+=(--cpus "$AIR_CPUS"); fi
if [[ -n "$GROUND_CPUS" ]]; then GROUND+=(--cpus "$GROUND_CPUS"); RECORDER+=(--cpus "$GROUND_CPUS"); fi

stop_all() {
  for pid in "${PIDS[@]}"; do kill -INT "$pid" 2>/dev/null || true; done
  local rc=0
  for pid in "${PIDS[@]}"; do wait "$pid" || rc=$?; done
  PIDS=()
  return $rc
}
trap 'stop_all; exit 130' INT TERM

start() {  # start NAME ARGS... : runs in the background, log in $OUT/NAME.log
  local name="$1"; shift
  "$@" > "$OUT/$name.log" 2>&1 &
  PIDS+=($!)
}

HW_CMD=("$BIN/hw_bridge" sim --config "$SIM_CONFIG" "${COMMON[@]}" "${AIR[@]}")
EF_CMD=("$BIN/edgeflow_service" "${COMMON[@]}" "${AIR[@]}" "${EF_RT[@]}")
CTL_CMD=("$BIN/controller_service" "${COMMON[@]}" "${AIR[@]}" "${CTL_RT[@]}")
GS_CMD=("$BIN/ground_console" --script "$SCRIPT" --headless "${COMMON[@]}" "${GROUND[@]}")

# The stack description the recording carries (efctl record --stack): every process's command
# line, as a YAML map (each line quoted the way a shell takes it back).
yaml_quote() { local s="$1"; s="${s//\\/\\\\}"; printf '"%s"' "${s//\"/\\\"}"; }
{
  echo "# EdgeFlight stack started by deploy/launch/stack.sh"
  echo "domain: $DOMAIN"
  echo "security: $(yaml_quote "$SECURITY")"
  echo "realtime: $REALTIME"
  echo "processes:"
  for name in hw_bridge edgeflow_service controller_service ground_console; do
    case "$name" in
      hw_bridge) cmd=("${HW_CMD[@]}") ;;
      edgeflow_service) cmd=("${EF_CMD[@]}") ;;
      controller_service) cmd=("${CTL_CMD[@]}") ;;
      ground_console) cmd=("${GS_CMD[@]}") ;;
    esac
    line="$(printf '%q ' "${cmd[@]}")"
    echo "  $name: $(yaml_quote "${line% }")"
  done
} > "$OUT/stack.yaml"

echo "stack: domain $DOMAIN, output in $OUT${SECURITY:+, secured with $SECURITY}, air side on CPU ${AIR_CPUS:-any}, ground on CPU ${GROUND_CPUS:-any}, real-time priorities $REALTIME"
start recorder "$BIN/efctl" record -o "$OUT/flight.mcap" --stack "$OUT/stack.yaml" --script "$SCRIPT" \
  "${COMMON[@]}" "${RECORDER[@]}"
start hw_bridge "${HW_CMD[@]}"
start edgeflow_service "${EF_CMD[@]}"
start controller_service "${CTL_CMD[@]}"
sleep 2
echo "stack: flying $(basename "$SCRIPT") (ground_console --headless)"
"${GS_CMD[@]}" | tee "$OUT/ground_console.log"
gs_rc=${PIPESTATUS[0]}
stop_all || { echo "stack: a process did not stop cleanly (see $OUT/*.log)" >&2; exit 1; }
trap - INT TERM
[[ $gs_rc == 0 ]] || { echo "stack: ground_console failed ($gs_rc)" >&2; exit 1; }

echo "stack: recording"
"$BIN/efctl" info "$OUT/flight.mcap" | tee "$OUT/info.txt"
echo "stack: report"
"$BIN/efctl" report "$OUT/flight.mcap" --plot "$OUT/flight.png" | tee "$OUT/report.txt"
echo "stack: plot in $OUT/flight.png"
