#!/usr/bin/env bash
# test_ranks.sh -- foam-ensemble gives the same bytes for 1 and 2 MPI ranks and 1 and 2
# threads (JSON with paths, and CSV), and refuses a bad spec with status 2.
# usage: test_ranks.sh FOAM_ENSEMBLE MPIEXEC
set -u
fe=$1 mpiexec=$2
# Open MPI never frees its own start-up allocations: under ASan (CI) only foam-ensemble's
# leaks would matter, and its code is the core's and jsonensemble.c's, leak-checked by the
# unit and API tests. Other sanitizer reports still fail the run.
export ASAN_OPTIONS="${ASAN_OPTIONS:-}${ASAN_OPTIONS:+:}detect_leaks=0"
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
run() { # np threads extra-args... > out
    local np=$1 th=$2; shift 2
    "$mpiexec" --allow-run-as-root --oversubscribe -np "$np" "$fe" --threads "$th" "$@"
}
fail=0
check() { if ! "$@"; then echo "FAILED: $*"; fail=1; fi; }
first=1
for spec in \
    '{"model":"meanfield","preset":"hex","cells":4000,"replicas":5,"seed":11,"times":{"from":0,"to":0.9,"every":0.05},"paths":true}' \
    '{"model":"network","preset":"voronoi","cells":1500,"replicas":3,"seed":3,"times":[0,0.25,0.5,0.75],"K":9}'; do
    echo "$spec" > "$dir/spec.json"
    run 1 1 "$dir/spec.json" > "$dir/a.json" || { echo "np 1 failed"; fail=1; }
    run 2 1 "$dir/spec.json" > "$dir/b.json" || { echo "np 2 failed"; fail=1; }
    check cmp "$dir/a.json" "$dir/b.json"
    check grep -q '"mean":{"t":\[' "$dir/a.json"
    [ $first = 1 ] || continue
    first=0 # threads and CSV on the first spec only (each mpirun costs a second)
    run 2 2 "$dir/spec.json" > "$dir/c.json" || { echo "np 2 x 2 threads failed"; fail=1; }
    run 1 1 --csv "$dir/spec.json" > "$dir/a.csv" || fail=1
    run 2 1 --csv "$dir/spec.json" > "$dir/b.csv" || fail=1
    check cmp "$dir/a.json" "$dir/c.json"
    check cmp "$dir/a.csv" "$dir/b.csv"
    # one header row and one row per time
    rows=$(wc -l < "$dir/a.csv")
    times=$(grep -o '"times":\[[^]]*\]' "$dir/a.json" | tr ',' '\n' | wc -l)
    check test "$rows" -eq $((times + 1))
done
echo '{"model":"meanfield","preset":"hex","cells":100,"replicas":2,"seed":1,"times":[0.5,0.2]}' > "$dir/bad.json"
run 2 1 "$dir/bad.json" > /dev/null 2> "$dir/err"
check test $? -eq 2
check grep -q ascending "$dir/err"
exit $fail
