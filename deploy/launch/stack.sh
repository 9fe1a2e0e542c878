#!/usr/bin/env bash
# Runs the EdgeFlight stack on one host: simulator, EdgeFlow, controller and a recorder, then a
# ground-station script; stops everything with SIGINT and prints the flight report.
#
#   deploy/launch/stack.sh [--domain N] [--out DIR] [--script FILE.yaml] [--bin DIR] [--sim-config FILE]
#                          [--security PKI_DIR]
#
# Logs, the recording (flight.mcap), the report and its plot land in --out (default out/demo).
# --security PKI_DIR (made by deploy/security/make-pki.sh) runs every process with DDS Security in
# its role: air for the simulator, EdgeFlow and the controller, ground for the console, recorder
# for efctl record (see deploy/security/README.md).
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
BIN="$ROOT/build/bin"
OUT="$ROOT/out/demo"
DOMAIN="${EF_DOMAIN_ID:-42}"
SCRIPT="$ROOT/deploy/launch/demo_flight.yaml"
SIM_CONFIG="$ROOT/deploy/config/sim_default.yaml"
SECURITY=""

while [[ $# -gt 0 ]]; do
  case "$1" in
    --domain) DOMAIN="$2"; shift 2 ;;
    --out) OUT="$2"; shift 2 ;;
    --script) SCRIPT="$2"; shift 2 ;;
    --bin) BIN="$2"; shift 2 ;;
    --sim-config) SIM_CONFIG="$2"; shift 2 ;;
    --security) SECURITY="$2"; shift 2 ;;
    -h|--help) sed -n '2,12p' "$0"; exit 0 ;;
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

echo "stack: domain $DOMAIN, output in $OUT${SECURITY:+, secured with $SECURITY}"
start recorder "$BIN/efctl" record -o "$OUT/flight.mcap" "${COMMON[@]}" "${RECORDER[@]}"
start hw_bridge "$BIN/hw_bridge" sim --config "$SIM_CONFIG" "${COMMON[@]}" "${AIR[@]}"
start edgeflow_service "$BIN/edgeflow_service" "${COMMON[@]}" "${AIR[@]}"
start controller_service "$BIN/controller_service" "${COMMON[@]}" "${AIR[@]}"
sleep 2
echo "stack: flying $(basename "$SCRIPT") (ground_console --headless)"
"$BIN/ground_console" --script "$SCRIPT" --headless "${COMMON[@]}" "${GROUND[@]}" | tee "$OUT/ground_console.log"
gs_rc=${PIPESTATUS[0]}
stop_all || { echo "stack: a process did not stop cleanly (see $OUT/*.log)" >&2; exit 1; }
trap - INT TERM
[[ $gs_rc == 0 ]] || { echo "stack: ground_console failed ($gs_rc)" >&2; exit 1; }

echo "stack: recording"
"$BIN/efctl" info "$OUT/flight.mcap" | tee "$OUT/info.txt"
echo "stack: report"
"$BIN/efctl" report "$OUT/flight.mcap" --plot "$OUT/flight.png" | tee "$OUT/report.txt"
echo "stack: plot in $OUT/flight.png"
