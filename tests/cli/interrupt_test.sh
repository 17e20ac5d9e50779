#!/usr/bin/env bash
# SIGINT and SIGTERM during a conversion remove the partial output and exit 128 + the signal.
# The input is a FIFO fed slowly, so the conversion is certainly half-way when the signal comes.
# Usage: interrupt_test.sh EVALT WORK [RUNNER...]
set -u
set -m  # job control: background jobs get their own process group and do not ignore SIGINT
evalt=$1 work=$2
shift 2
rm -rf "$work" && mkdir -p "$work" || exit 1
failures=0
for signal in INT TERM; do
  rm -f "$work"/in.csv "$work"/out.csv*
  mkfifo "$work/in.csv"
  # More than the reader's 1 MiB chunk, so that it gets going and opens the output.
  { printf 't,x,y,p\n'; seq 1 200000 | awk '{ print $1 ",1,1,1" }'; sleep 30; } > "$work/in.csv" &
  feeder=$!
  "$@" "$evalt" convert "$work/in.csv" "$work/out.csv" &
  pid=$!
  started=no
  for _ in $(seq 1 200); do  # wait until the partial output exists
    if ls "$work"/out.csv.partial-* > /dev/null 2>&1; then
      started=yes
      break
    fi
    sleep 0.05
  done
  if [ "$started" != yes ]; then
    echo "SIG$signal: the conversion never opened its output"
    failures=$((failures + 1))
  fi
  sleep 0.2
  kill -s "$signal" "$pid"
  wait "$pid"
  rc=$?
  kill "$feeder" 2> /dev/null
  wait "$feeder" 2> /dev/null
  want=$([ "$signal" = INT ] && echo 130 || echo 143)
  if [ "$rc" != "$want" ]; then
    echo "SIG$signal: exit $rc, want $want"
    failures=$((failures + 1))
  fi
  if ls "$work"/out.csv* > /dev/null 2>&1; then
    echo "SIG$signal left: $(ls "$work"/out.csv*)"
    failures=$((failures + 1))
  fi
done
exit $failures
