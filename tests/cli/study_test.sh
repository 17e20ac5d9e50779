#!/usr/bin/env bash
# evalt study on the bundled smoke spec: the exact rows and columns, a second call that does
# no work, a study killed halfway and called again, and --emit-jobs run by xargs then
# --collect, each giving the same results as a direct run (but the timing columns, last).
# Usage: study_test.sh EVALT SPEC WORK
set -u
set -m  # background jobs get their own process group
evalt=$1 spec=$2 work=$3
rm -rf "$work" && mkdir -p "$work" || exit 1
failures=0
fail() {
  echo "FAIL: $*"
  failures=$((failures + 1))
}
accuracy() { sed -E 's/,[^,]*,[^,]*$//' "$1"; }  # results.csv without the timings

out=$("$evalt" study "$spec" --out "$work/direct" -j 2) || fail "direct run: exit $?"
header='flight,scenario,duration,seed,resolution,efps,variant,events_total,duration_s,slices,mean_meps,peak_meps,mre,mae_m,rmse_m,p90_rel_error,coverage,min_gt_m,mre_raw,coverage_raw,fresh_fraction,held_fraction,within_2sigma,realtime_fraction,mean_process_ms'
[ "$(head -n 1 "$work/direct/results.csv")" = "$header" ] || fail "results.csv header: $(head -n 1 "$work/direct/results.csv")"
rows=$(tail -n +2 "$work/direct/results.csv" | sed -E 's/^[0-9a-f]{16},//' | cut -d, -f1-6)
want=$'mission,1.5,1,160x120,1000,default\nmission,1.5,1,160x120,1000,low-pass\nmission,1.5,2,160x120,1000,default\nmission,1.5,2,160x120,1000,low-pass'
[ "$rows" = "$want" ] || fail "results.csv rows:"$'\n'"$rows"
# Every row has every column, and the default pipeline is accurate on these flights.
awk -F, -v n=25 'NR > 1 && NF != n { bad = 1 } NR > 1 && $7 == "default" && !($13 < 0.15) { bad = 1 } END { exit bad }' \
  "$work/direct/results.csv" || fail "a row lacks columns or the default MRE is not below 15 %"
grep -q '^| default | 2 | 2 | ' "$work/direct/summary.md" || fail "summary.md: $(cat "$work/direct/summary.md")"

out=$("$evalt" study "$spec" --out "$work/direct" -j 2) || fail "second run: exit $?"
case "$out" in *"0 flights run, 2 already done"*) ;; *) fail "second run did work: $out" ;; esac

# Killed once the first flight's results are in, then called again.
"$evalt" study "$spec" --out "$work/killed" -j 1 > /dev/null &
pid=$!
for _ in $(seq 1 400); do
  [ "$(find "$work/killed/cells" -name '*.json' 2> /dev/null | wc -l)" -ge 2 ] && break
  sleep 0.05
done
kill -s TERM -- -"$pid" 2> /dev/null
wait "$pid" 2> /dev/null
[ -e "$work/killed/results.csv" ] && fail "the killed study wrote results.csv"
"$evalt" study "$spec" --out "$work/killed" -j 1 > /dev/null || fail "resumed run: exit $?"
[ "$(accuracy "$work/killed/results.csv")" = "$(accuracy "$work/direct/results.csv")" ] || fail "resumed results differ"
find "$work/killed" -name '*.partial-*' -o -type d -name flight | grep -q . && fail "leftovers after resuming"

# The jobs written out, run by xargs (for GNU parallel or a Slurm array), then collected.
"$evalt" study "$spec" --out "$work/jobs" --emit-jobs "$work/jobs.txt" > /dev/null || fail "--emit-jobs: exit $?"
[ "$(wc -l < "$work/jobs.txt")" = 2 ] || fail "jobs.txt: $(cat "$work/jobs.txt")"
xargs -d '\n' -P 2 -I{} sh -c {} < "$work/jobs.txt" || fail "the jobs failed"
"$evalt" study "$spec" --out "$work/jobs" --collect > /dev/null || fail "--collect: exit $?"
[ "$(accuracy "$work/jobs/results.csv")" = "$(accuracy "$work/direct/results.csv")" ] || fail "collected results differ"

# A spec edited (validly) after its jobs were written: each job refuses in one line, exit 2, and
# --collect names the results missing, exit 2 (the jobs ran the new spec, and it said "missing"
# with exit 0).
cp "$spec" "$work/edited.yaml"
"$evalt" study "$work/edited.yaml" --out "$work/edited" --emit-jobs "$work/edited.txt" > /dev/null || fail "--emit-jobs (edited): exit $?"
sed -i 's/^min_gt_m: 1$/min_gt_m: 2/' "$work/edited.yaml"
err=$(sh -c "$(head -n 1 "$work/edited.txt")" 2>&1 > /dev/null)
rc=$?
[ "$rc" = 2 ] || fail "a job of an edited spec: exit $rc"
[ "$(printf '%s\n' "$err" | wc -l)" = 1 ] || fail "a job of an edited spec: more than one line: $err"
case "$err" in *"edited.yaml: changed since its study read it"*) ;; *) fail "a job of an edited spec: $err" ;; esac
find "$work/edited/cells" -name '*.json' | grep -q . && fail "a job of an edited spec wrote a result"
err=$("$evalt" study "$work/edited.yaml" --out "$work/edited" --collect 2>&1 > /dev/null)
rc=$?
[ "$rc" = 2 ] || fail "--collect with results missing: exit $rc"
case "$err" in *"4 of 4 results missing ("*"/default, "*) ;; *) fail "--collect with results missing: $err" ;; esac

# Another spec's study into a folder is refused (it mixed the two), as is a second run into it
# at the same time (flock); both exit 2 in one line before anything runs.
err=$("$evalt" study "$work/edited.yaml" --out "$work/direct" 2>&1 > /dev/null)
rc=$?
[ "$rc" = 2 ] || fail "another spec's study into a folder: exit $rc"
case "$err" in *"direct: holds the study of "*"smoke.yaml (study-spec.txt), not of "*"edited.yaml"*) ;; *) fail "another spec's study: $err" ;; esac
err=$(flock "$work/direct/lock" "$evalt" study "$spec" --out "$work/direct" 2>&1 > /dev/null)
rc=$?
[ "$rc" = 2 ] || fail "a second run at once: exit $rc"
case "$err" in *"lock: another evalt study is running into this folder"*) ;; *) fail "a second run at once: $err" ;; esac

# The printed --collect hint is quoted for a shell: a path with a space and a quote reads back whole.
mkdir -p "$work/a b" && cp "$spec" "$work/a b/it's.yaml"
out=$("$evalt" study "$work/a b/it's.yaml" --out "$work/a b/out" --emit-jobs "$work/a b/jobs.txt") || fail "--emit-jobs (quoted): exit $?"
hint=${out##*then: }
eval "set -- $hint"
[ "$#:$3:$5:$6" = "6:$work/a b/it's.yaml:$work/a b/out:--collect" ] || fail "the hint does not read back: $hint"

# A bad spec: one line naming the file, line and key, exit 2, before anything runs.
printf 'flights:\n  seed: [1, 2]\n  efps: 50\n' > "$work/bad.yaml"
err=$("$evalt" study "$work/bad.yaml" --out "$work/bad" 2>&1 > /dev/null)
rc=$?
[ "$rc" = 2 ] || fail "bad spec: exit $rc"
[ "$(printf '%s\n' "$err" | wc -l)" = 1 ] || fail "bad spec: more than one line: $err"
case "$err" in *"bad.yaml:3:9: key 'efps' must be 100..15000"*) ;; *) fail "bad spec message: $err" ;; esac
[ -e "$work/bad" ] && fail "a bad spec created its output folder"

[ "$failures" = 0 ] && echo "study: all passed"
exit "$failures"
