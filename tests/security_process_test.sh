#!/bin/sh
# DDS Security (runs unprivileged): `auvmap certs` for a fleet file, then
# the checks of security_check.cpp with those files (a fleet's secure
# participants talk, a rogue one on the domain learns and injects nothing,
# access control per role, another fleet's credentials refused, a clean
# exit with the rogue present); a secure mission with rogues, a relay
# forger and a Cyclone DDS rogue present, where the operator's weights set
# in the live view still reach every agent; and the command's bad input.
set -u
TOOL=$1
SRC=$2
CHECK=$3
CYCLONE=$4
SIM=$5
COMMANDER=$6
. "$SRC/tests/lib.sh"
D=${AUVMAP_TEST_DOMAIN:-110}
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
# The subjects are random, the operator's list says whose each is.
echo "$subject" | grep -qE '^CN=[0-9a-f]{32}$' || fail "agent-1's subject is not random: $subject"
grep -qx "agent-1 $subject" certs/identities.txt || fail "identities.txt does not name agent-1's subject"
grep -q "agent-1" certs/agent-1.permissions.xml && fail "agent-1's permissions name it"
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
# An expired certificate: agent-1's identity issued by the fleet's CA for
# a day in 2020 (openssl ca can set the dates), everything else valid.
mkdir -p expired ca-db && cp certs/* expired/ && : > ca-db/index.txt && echo 1000 > ca-db/serial
printf '[ca]\ndefault_ca = d\n[d]\ndatabase = ca-db/index.txt\nserial = ca-db/serial\nnew_certs_dir = ca-db\ndefault_md = sha256\npolicy = p\n[p]\ncommonName = supplied\n' > ca.cnf
cn=$(openssl x509 -in certs/agent-1.pem -noout -subject -nameopt RFC2253 | sed 's/^subject=CN=//')
openssl req -new -key certs/agent-1.key -subj "/CN=$cn" -out expired.csr 2> /dev/null &&
  openssl ca -batch -config ca.cnf -cert certs/ca.pem -keyfile certs/ca.key -in expired.csr -out expired/agent-1.pem \
    -startdate 20200101000000Z -enddate 20200102000000Z -notext > /dev/null 2>&1 || fail "could not make an expired certificate"
openssl x509 -in expired/agent-1.pem -noout -checkend 0 > /dev/null && fail "the certificate made to be expired is not"
D=$((D + 1))
timeout 30 "$CHECK" --expired expired certs "$D" > expired.log 2>&1 || { cat expired.log; fail "the expired certificate was accepted"; }
grep -E "^(ok|FAIL)|refused at creation" expired.log | cut -c1-160

# Withdrawal: agent-2 withdrawn from t = 30 s by the fleet's authority.
"$TOOL" certs "$SRC/tests/data/fleet3.yaml" --out certs3 2> /dev/null || fail "certs for the scenario"
cp -r certs3 certs3w
"$TOOL" withdraw certs3w agent-2 --from-t 30 2> withdraw.log || fail "withdraw: $(cat withdraw.log)"
cat withdraw.log
grep -q "^withdraw agent-2 subject=CN=[0-9a-f]* signing_key_sha256=[0-9a-f]* from_t_s=30$" certs3w/withdrawn.txt ||
  fail "the list: $(cat certs3w/withdrawn.txt)"
openssl smime -verify -in certs3w/withdrawn.p7s -CAfile certs3w/ca.pem -out /dev/null 2> /dev/null || fail "the list is not signed"
openssl verify -crl_check -CAfile certs3w/ca.pem -CRLfile certs3w/crl.pem certs3w/agent-2.pem > crl.log 2>&1 &&
  fail "agent-2's certificate is not revoked"
grep -q "certificate revoked" crl.log || fail "the revocation list: $(cat crl.log)"
openssl verify -crl_check -CAfile certs3w/ca.pem -CRLfile certs3w/crl.pem certs3w/agent-1.pem > /dev/null || fail "agent-1 revoked"
"$TOOL" withdraw certs3w sim 2> bad-withdraw.log && fail "the simulator's identity was withdrawn"
grep -q "identity = sim: must be a vehicle's agent-<id>" bad-withdraw.log || fail "bad withdraw: $(cat bad-withdraw.log)"
D=$((D + 1))
timeout 60 "$CHECK" --withdrawn certs3w certs3 "$D" > withdrawn.log 2>&1 || { cat withdrawn.log; fail "the withdrawn identity"; }
grep -E "^(ok|FAIL)" withdrawn.log

# Commands only from their own agent: the secure simulator in lockstep
# with agents 2 and 3 commanding their vehicles and vehicle 1 silent (its
# agent never comes, so it drifts). In run "forged" agent-2's identity also
# writes commands naming vehicle 1, hard over at full power, in every
# partition it may write; its writer in vehicle 1's partition is refused.
# Vehicle 1's trajectory is the same bit for bit as without the forger.
commands_run() {  # NAME DOMAIN [agent-2's commander args]
  name=$1 dom=$2; shift 2
  timeout 90 "$SIM" --scenario "$SRC/tests/data/fleet3.yaml" --vehicles-dir "$SRC/vehicles" --domain "$dom" \
    --transport localhost --security certs3 --duration 12 --start-timeout-s 15 --step-timeout-ms 500 --miss-limit 1 \
    --record "$name.rec" 2> "$name.sim.log" &
  sim=$!
  timeout 90 "$COMMANDER" --domain "$dom" --vehicles 2 --steps 12 --security certs3 --identity agent-2 "$@" \
    > "$name.agent-2.out" 2> "$name.agent-2.err" &
  c2=$!
  timeout 90 "$COMMANDER" --domain "$dom" --vehicles 3 --steps 12 --security certs3 --identity agent-3 > /dev/null 2>&1 &
  c3=$!
  wait $sim || fail "the secure simulator of run $name exited $?: $(tail -3 "$name.sim.log")"
  wait $c2; wait $c3
}
D=$((D + 1)); commands_run plain "$D" &
plain=$!
D=$((D + 1)); commands_run forged "$D" --forge-as 1
wait $plain
cat forged.agent-2.out
grep -q "a writer of actuators in vehicle-1: refused" forged.agent-2.out || fail "agent-2 made a writer of vehicle 1's commands"
grep -q "a writer of setpoints in vehicle-1: refused" forged.agent-2.out || fail "agent-2 made a writer of vehicle 1's setpoints"
grep -q "forged [1-9][0-9]* commands naming vehicle 1" forged.agent-2.out || fail "the forger sent nothing"
grep "commands refused for naming another vehicle" forged.sim.log
grep -q "commands refused for naming another vehicle than the partition they were written in: [1-9]" forged.sim.log ||
  fail "the simulator saw none of the forgeries in agent-2's partition"
grep -q "finished at step 12" forged.sim.log || fail "the forged run did not finish: $(grep finished forged.sim.log)"
grep '^v,[0-9]*,1,' plain.rec > plain.v1; grep '^v,[0-9]*,1,' forged.rec > forged.v1
[ "$(wc -l < plain.v1)" -ge 12 ] || fail "vehicle 1's trajectory is missing"
cmp -s plain.v1 forged.v1 || fail "the forged commands moved vehicle 1"
echo "vehicle 1: the same $(wc -l < plain.v1) steps with and without agent-2's forged commands"

# A secure mission (fleet3, 60 s at 5x, the scenario's identities) with a
# rogue participant on its domain throughout, and a fleet member gone bad
# (agent-2's DDS identity) relaying forgeries of vehicle 1's next
# measurements: nothing lost, the rogue heard nothing and none of its
# forgeries reached the store, every receiver dropped the relayed ones and
# vehicle 1's stored measurements are exactly its own.
D=$((D + 1))
timeout 90 "$CHECK" --rogue "$D" 40 > rogue.log 2>&1 &
rogue=$!
timeout 90 "$CHECK" --relay-forger certs3 "$D" 40 > forger.log 2>&1 &
forger=$!
# A second implementation without credentials: Cyclone DDS on the loopback
# with unicast discovery (as in the interop test), reading and forging.
CYCLONEDDS_URI=$CYCLONE_LOOPBACK \
  timeout 60 "$CYCLONE" "$D" cyclone.txt 25 0 forge > cyclone.log 2>&1 &
cyclone=$!
# A plain listener: what the announcements say.
timeout 60 "$CHECK" --listen "$D" 25 > listen.log 2>&1 &
listener=$!
timeout 120 "$TOOL" run "$SRC/tests/data/fleet3.yaml" --duration 60 --realtime 5 --domain "$D" --out secure --security certs3 \
  --vehicles-dir "$SRC/vehicles" --no-progress 2> secure.log &
secure=$!
# The operator's weights through the live view reach the agents with the
# field server's identity (its permissions let it publish them).
has_url() { grep -q '"http_url":"http' secure/progress.json 2>/dev/null; }
wait_for 300 "the secure field server has no live view" has_url
"$PY" - <<'PYEOF' || fail "the live view refused the weights"
import json, urllib.request
url = json.load(open("secure/progress.json"))["http_url"]
body = json.dumps({"alpha_zone": 2, "zones": [{"kind": "forbidden", "polygon": [[90, 90], [90, 110], [110, 110], [110, 90]]}]})
reply = json.load(urllib.request.urlopen(urllib.request.Request(url + "api/weights", body.encode(), {"Content-Type": "application/json"})))
assert reply["accepted"]["revision"] == 1, reply
PYEOF
wait $secure || fail "the secure mission exited $?"
for a in 1 2 3; do
  grep -q "weights revision 1 applied" "secure/logs/auvmap-agent-$a.log" || fail "agent $a did not apply the operator's weights"
done
wait $rogue
wait $forger
wait $cyclone
wait $listener
# Nothing learned by listening: every secure participant's announcement
# (the part of discovery DDS Security leaves in clear) names no vehicle,
# role, fleet or program; its subjects are random.
"$PY" - <<'PYEOF' || fail "a secure announcement says who it is"
import re
lines = [l for l in open("listen.log") if l.startswith("announced:")]
secure = [l for l in lines if "identity token 'DDS:Auth:PKI-DH:1.0'" in l]
assert len(secure) >= 5, "%d secure participants announced (sim, field server, three agents, the forger):\n%s" % (len(secure), "".join(lines))
words = re.compile(r"agent|sim\b|sim-|field|operator|vehicle|fleet|auvmap|rogue", re.I)
for l in secure:
    assert not words.search(l), "names a role: " + l
    assert re.search(r"name ''", l), "has a name: " + l
    assert re.search(r"dds\.cert\.sn=/?CN=[0-9a-f]{32}\b", l), "the subject is not random: " + l
    assert "physical_data" not in l, "names its host, user or process: " + l
print("listener: %d secure participants announced, none says who it is; e.g. %s" % (len(secure), secure[0].strip()[:300]))
PYEOF
grep "cyclone reader" cyclone.log
grep -q "forged sent [1-9]\|; [1-9][0-9]* forged sent" cyclone.log || fail "the Cyclone rogue could not forge"
# What Cyclone read of the mission (the other rogue's forgeries, seq from
# 1000000, are between rogues).
leaked=$(awk '($1 == "m" && $3 < 1000000) || $1 == "p"' cyclone.txt | wc -l)
[ "$leaked" -eq 0 ] || fail "the Cyclone rogue read $leaked samples of the secure mission"
grep "rogue heard" rogue.log
grep "relay forger" forger.log
grep -q "relay forger sent [1-9]" forger.log || fail "the relay forger sent nothing"
grep -q "rogue heard 0 samples" rogue.log || fail "the rogue heard the secure mission"
"$PY" "$SRC/tests/check_mission.py" secure --min-taken 180 || fail "the secure mission lost measurements"
forged=$("$PY" -c "import sqlite3; print(sqlite3.connect('secure/measurements.sqlite').execute('SELECT COUNT(*) FROM measurement WHERE seq >= 1000000 OR value = 99 OR value = 77').fetchone()[0])")
[ "$forged" = 0 ] || fail "$forged forged measurements in the store"
grep -q '"security": true' secure/summary.json || fail "the summary does not say security was on"
# Vehicle 1's measurements in the store are exactly those of its own
# journal; every receiver dropped forgeries.
"$PY" - <<'PYEOF' || fail "a forged relay reached the store"
import sqlite3
cols = "seq, t, px, py, pz, value, r, sig"
own = sqlite3.connect("secure/journals/agent-1.db").execute("SELECT %s FROM measurement WHERE origin = 1 ORDER BY seq" % cols).fetchall()
stored = sqlite3.connect("secure/measurements.sqlite").execute("SELECT %s FROM measurement WHERE origin = 1 ORDER BY seq" % cols).fetchall()
assert own == stored and len(own) >= 60, "vehicle 1: %d in its journal, %d stored, equal: %s" % (len(own), len(stored), own == stored)
assert all(r[7] is not None and len(r[7]) == 64 for r in stored), "unsigned rows in the store"
print("vehicle 1: the %d stored measurements are its own, each with its signature" % len(stored))
PYEOF
for p in auvmap-fieldserver auvmap-agent-1 auvmap-agent-3; do
  n=$(sed -n 's/.*security on: \([0-9]*\) measurements dropped.*/\1/p' "secure/logs/$p.log" | tail -n 1)
  echo "$p dropped ${n:-none} forged measurements"
  [ "${n:-0}" -gt 0 ] || fail "$p did not drop the forgeries"
done
echo "security test passed"
