#!/bin/sh
# Every `./auvmap COMMAND` the README and docs/ show is a command the entry
# script knows: `./auvmap COMMAND --help` (with the subcommand for `sim`)
# answers with its usage and status 0, and runs nothing else.
#   docs_commands_test.sh SOURCE_DIR BUILD_DIR
set -eu
ROOT=$1
export AUVMAP_BUILD_DIR=$2
fail() { echo "FAIL: $*" >&2; exit 1; }
docs="$ROOT/README.md"
[ -d "$ROOT/docs" ] && docs="$docs $(find "$ROOT/docs" -name '*.md' | sort | tr '\n' ' ')"
# shellcheck disable=SC2086
commands=$(grep -ho '\./auvmap [a-z][a-z-]*\( [a-z][a-z-]*\)\?' $docs | sed 's|^\./auvmap ||' |
  awk '{ if ($1 == "sim") print $1 " " $2; else print $1 }' | sort -u)
[ -n "$commands" ] || fail "no ./auvmap command found in $docs"
echo "$commands" | while read -r cmd sub; do
  out=$(mktemp)
  # shellcheck disable=SC2086
  if ! "$ROOT/auvmap" $cmd $sub --help > "$out" 2>&1; then
    cat "$out" >&2
    fail "./auvmap $cmd $sub --help exits $?"
  fi
  grep -q "unknown command" "$out" && fail "./auvmap $cmd: $(cat "$out")"
  [ -s "$out" ] || fail "./auvmap $cmd $sub --help printed nothing"
  grep -qi -- "$cmd" "$out" || fail "./auvmap $cmd $sub --help does not describe $cmd: $(head -n 3 "$out")"
  echo "ok: ./auvmap $cmd $sub --help ($(wc -l < "$out") lines)"
  rm -f "$out"
done
# An unknown command is refused with status 2.
if "$ROOT/auvmap" no-such-command --help > /dev/null 2>&1; then fail "an unknown command was accepted"; fi
echo "every documented command answers --help"
