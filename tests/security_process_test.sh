#!/bin/sh
# DDS Security (runs unprivileged): `auvmap certs` for a fleet file, then
# the checks of security_check.cpp with those files (a fleet's secure
# participants talk, a rogue one on the domain learns and injects nothing,
# access control per role, another fleet's credentials refused, a clean
# exit with the rogue present); and the command's bad input.
set -u
TOOL=$1
SRC=$2
CHECK=$3
. "$SRC/tests/lib.sh"
D=${AUVMAP_TEST_DOMAIN:-92}
printf 'scenario: %s/tests/data/fleet3.yaml\n' "$SRC" > fleet.yaml
fleet_hosts >> fleet.yaml
"$TOOL" certs fleet.yaml --out certs 2> certs.log || fail "certs exited $?"
grep -q "6 identities (sim, fieldserver, agent-1, agent-2, agent-3, operator)" certs.log || fail "the identities"
for f in ca.pem governance.p7s agent-2.pem agent-2.key agent-2.permissions.p7s operator.permissions.p7s; do
  [ -s "certs/$f" ] || fail "certs/$f missing"
done
[ "$(stat -c %a certs/agent-2.key)" = 600 ] || fail "a key readable by others"
[ "$(stat -c %a certs/ca.key)" = 600 ] || fail "the CA key readable by others"
openssl verify -CAfile certs/ca.pem certs/agent-3.pem > /dev/null || fail "agent-3's certificate does not verify"
openssl smime -verify -in certs/governance.p7s -CAfile certs/ca.pem -out /dev/null 2> /dev/null || fail "the governance signature"
subject=$(openssl x509 -in certs/agent-1.pem -noout -subject -nameopt RFC2253 | sed 's/^subject=//')
grep -q "<subject_name>$subject</subject_name>" certs/agent-1.permissions.xml || fail "the subject name is not the certificate's ($subject)"
# Bad input: an existing set is kept unless --overwrite; a bad fleet file.
"$TOOL" certs fleet.yaml --out certs 2> again.log
[ $? -eq 2 ] && grep -q "already holds a fleet's certificates" again.log || fail "an existing set was not refused"
printf 'scenario: %s/tests/data/fleet3.yaml\nhosts: []\n' "$SRC" > empty.yaml
"$TOOL" certs empty.yaml --out none 2> empty.log
[ $? -eq 2 ] || fail "a fleet without hosts was accepted"
# Another fleet: its own authority.
sed 's/^scenario:/# another fleet\nscenario:/' fleet.yaml > other.yaml
"$TOOL" certs other.yaml --out other 2> /dev/null || fail "certs for the other fleet"
timeout 60 "$CHECK" certs other "$D" > check.log 2>&1
rc=$?
cat check.log | grep -v "^\[" || true
[ $rc -eq 0 ] || fail "security checks (exit $rc)"
# A secure mission (fleet3, 60 s lockstep, the scenario's identities) with
# a rogue participant on its domain throughout: nothing lost, the rogue
# heard nothing and none of its forgeries reached the store.
D=$((D + 1))
"$TOOL" certs "$SRC/tests/data/fleet3.yaml" --out certs3 2> /dev/null || fail "certs for the scenario"
"$CHECK" --rogue "$D" 40 > rogue.log 2>&1 &
rogue=$!
timeout 120 "$TOOL" run "$SRC/tests/data/fleet3.yaml" --duration 60 --domain "$D" --out secure --security certs3 \
  --vehicles-dir "$SRC/vehicles" --no-progress 2> secure.log || fail "the secure mission exited $?"
wait $rogue
grep "rogue heard" rogue.log
grep -q "rogue heard 0 samples" rogue.log || fail "the rogue heard the secure mission"
"$PY" "$SRC/tests/check_mission.py" secure --min-taken 180 || fail "the secure mission lost measurements"
forged=$("$PY" -c "import sqlite3; print(sqlite3.connect('secure/measurements.sqlite').execute('SELECT COUNT(*) FROM measurement WHERE seq >= 1000000 OR value = 99').fetchone()[0])")
[ "$forged" = 0 ] || fail "$forged forged measurements in the store"
grep -q '"security": true' secure/summary.json || fail "the summary does not say security was on"
echo "security test passed"
