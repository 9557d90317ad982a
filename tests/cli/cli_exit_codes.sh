#!/bin/sh
# The real pdsgen executable as a shell or build system sees it: exit codes 0, 1 and 2, one
# line on stderr for errors, nothing on stdout then, no progress when stderr is not a terminal,
# and no stray files. Usage: cli_exit_codes.sh PATH_TO_PDSGEN
set -u
pdsgen=$1
dir=$(mktemp -d /tmp/pdsgen-cli-XXXXXX)
trap 'rm -rf "$dir"' EXIT
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }

# expect CODE ARGS...: runs pdsgen, checks the exit code, keeps stdout and stderr.
expect() {
  want=$1
  shift
  "$pdsgen" "$@" >"$dir/out" 2>"$dir/err"
  got=$?
  [ "$got" -eq "$want" ] || fail "pdsgen $*: exit $got, expected $want"
}

expect 0 --help
grep -q "Exit status: 0 success, 1 runtime or I/O failure" "$dir/out" || fail "--help lacks exit codes"

expect 0 --version
grep -Eqx "pdsgen [0-9]+\.[0-9]+\.[0-9]+" "$dir/out" || fail "--version: $(cat "$dir/out")"

expect 2 --radius -1
[ "$(wc -l <"$dir/err")" -eq 1 ] || fail "usage error is not one line: $(cat "$dir/err")"
grep -q -- "--radius" "$dir/err" || fail "usage error does not name --radius"
[ -s "$dir/out" ] && fail "usage error wrote to stdout"

mkdir "$dir/work"
expect 1 --tile 32 --radius 2 -o "$dir/work/ok.csv" -o "$dir/work/missing/p.csv"
[ "$(wc -l <"$dir/err")" -eq 1 ] || fail "runtime error is not one line: $(cat "$dir/err")"
[ -z "$(ls -A "$dir/work")" ] || fail "stray files after a failure: $(ls -A "$dir/work")"

expect 0 --tile 32 --radius 2 -o "$dir/work/ok.csv" -o "$dir/work/m.png"
[ -s "$dir/err" ] && fail "stderr is not a terminal, yet something was printed: $(cat "$dir/err")"
[ "$(ls -A "$dir/work" | tr '\n' ' ')" = "m.png ok.csv " ] || fail "files: $(ls -A "$dir/work")"

expect 0 --tile 64 --radius 4
grep -Eq "^[0-9]+ points, coverage 0\.[0-9]+, [0-9.]+ CPU seconds$" "$dir/out" ||
  fail "summary line: $(cat "$dir/out")"

# --input - reads standard input as it arrives: garbage ends the run at its first line, a
# stream without line breaks at 1 MiB, an endless valid stream at the memory budget. The
# garbage starts with a letter: random bytes alone begin with a line break or a '#' (an empty
# or comment line, skipped) once in 128 runs, and the first bad line is then the second.
{ printf 'x'; cat /dev/urandom; } | "$pdsgen" --tile 32 --input - -o "$dir/work/in.png" \
  >"$dir/out" 2>"$dir/err"
got=$?
[ "$got" -eq 2 ] || fail "urandom on stdin: exit $got"
grep -q "^pdsgen: --input: <stdin>:1: " "$dir/err" || fail "urandom on stdin: $(cat "$dir/err")"
expect 2 --tile 32 --input - -o "$dir/work/in.png" </dev/zero
grep -q "<stdin>:1: a line longer than 1.0 MiB" "$dir/err" || fail "zeros on stdin: $(cat "$dir/err")"
yes "1 2" | "$pdsgen" --tile 32 --input - -o "$dir/work/in.png" --max-memory 64M \
  >"$dir/out" 2>"$dir/err"
got=$?
[ "$got" -eq 2 ] || fail "endless stdin: exit $got"
grep -q "the most the memory budget allows (--max-memory)" "$dir/err" ||
  fail "endless stdin: $(cat "$dir/err")"
[ "$(wc -l <"$dir/err")" -eq 1 ] || fail "stdin errors are not one line: $(cat "$dir/err")"
[ -e "$dir/work/in.png" ] && fail "a failed --input - left in.png"
# A pipeline: points on stdout, read back on stdin, the same bytes as through a file.
"$pdsgen" --tile 64 --radius 4 -o - >"$dir/piped.csv" || fail "-o - failed"
"$pdsgen" --tile 64 --input - -o - <"$dir/piped.csv" >"$dir/again.csv" || fail "--input - failed"
cmp -s "$dir/piped.csv" "$dir/again.csv" || fail "-o - | --input - -o - changed the points"

[ "$failures" -eq 0 ] && echo "all exit-code checks passed"
exit "$failures"
