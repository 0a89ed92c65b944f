#!/bin/sh
# The live web view in a real browser (Debian's chromium, headless, driven
# by playwright-core from npm) during a short NMPC mission on view3 (a 3D
# grid with an eddy), paced at 2x real time, over HTTPS with the
# certificate and tokens of `auvmap certs` (a read-only session and the
# operator's, each by the page's login), with a stuck browser (an event
# stream nobody reads) connected all along:
# - tests/web/view_test.mjs: the page goes live at 2 Hz or more, the layers
#   draw, the depth slider spans the layers, every vehicle's marker is
#   where the field server says it is, an area of high interest drawn with
#   the mouse beside a vehicle is accepted, and the next plans enter it;
# - a DDS subscriber on the domain takes the MissionWeights the field
#   server published for it, with the drawn corners;
# - every agent applied it, and the mission completed (its speed is
#   reported: lockstep, it is the machine's, not the browser's).
set -u
TOOL=$1
SRC=$2
LISTENER=$3
WEB=$4  # the build tree's directory for the npm packages
. "$SRC/tests/lib.sh"
D=${AUVMAP_TEST_DOMAIN:-120}
command -v node > /dev/null || fail "node is missing (./auvmap test installs nodejs and npm)"
[ -x "${AUVMAP_CHROMIUM:-/usr/bin/chromium}" ] || fail "chromium is missing (./auvmap test installs Debian's chromium)"
# playwright-core, as the lock file pins it, once per build tree.
mkdir -p "$WEB"
if ! cmp -s "$SRC/tests/web/package-lock.json" "$WEB/package-lock.json" || [ ! -d "$WEB/node_modules/playwright-core" ]; then
  cp "$SRC/tests/web/package.json" "$SRC/tests/web/package-lock.json" "$WEB/" &&
    (cd "$WEB" && timeout 300 npm ci --no-audit --no-fund --ignore-scripts > npm.log 2>&1) || fail "npm ci: $(tail -n 3 "$WEB/npm.log")"
fi
cp "$SRC/tests/web/view_test.mjs" "$WEB/"

# Solves end by their iteration limit, not the clock (a generous time
# budget): a loaded machine slows the lockstep mission, not the plans.
# As at sea: HTTPS with the certificate `auvmap certs` made, the operator's
# token and a read-only one (the page logs in; no token in any address).
"$TOOL" certs "$SRC/tests/data/view3.yaml" --out certs 2> certs.log || fail "certs: $(cat certs.log)"
export AUVMAP_VIEW_TOKEN="$(head -n 1 certs/operator.token)" AUVMAP_VIEW_VIEWER_TOKEN="$(head -n 1 certs/viewer.token)"
# Chromium trusts the live view's certificate by its public key's hash.
export AUVMAP_VIEW_SPKI="$(openssl x509 -in certs/liveview.pem -pubkey -noout | openssl pkey -pubin -outform der |
  openssl dgst -sha256 -binary | base64)"
openssl verify -CAfile certs/ca.pem certs/liveview.pem > /dev/null || fail "the live view's certificate is not the fleet's"
timeout 300 "$TOOL" run "$SRC/tests/data/view3.yaml" --pace 2 --time-budget-ms 2000 --duration 150 --domain "$D" --out run \
  --http 127.0.0.1:0 --http-token-file certs/operator.token --http-viewer-token-file certs/viewer.token \
  --http-cert certs/liveview.pem --http-key certs/liveview.key --vehicles-dir "$SRC/vehicles" --no-progress 2> run.log &
run=$!
"$LISTENER" --domain "$D" --seconds 280 --until-revision 1 > weights.out 2> listener.log &
listener=$!
url() { "$PY" -c "import json,sys; print(json.load(open(sys.argv[1]))['http_url'] or '')" run/progress.json 2>/dev/null; }
has_url() { [ -n "$(url)" ]; }
wait_for 300 "the field server did not say where its live view is" has_url
URL=$(url)
case "$URL" in https://127.0.0.1:*/) ;; *) fail "the live view's address $URL is not HTTPS, or carries more" ;; esac
"$PY" - "$URL" <<'PYEOF' || fail "the live view's access"
import json, ssl, sys, urllib.error, urllib.request
base, tls = sys.argv[1], ssl.create_default_context(cafile="certs/ca.pem")  # verified against the fleet's CA
def status(path, **kw):
    try:
        return urllib.request.urlopen(urllib.request.Request(base + path, **kw), context=tls).status
    except urllib.error.HTTPError as e:
        return e.code
assert status("api/config") == 401, "the API without a session"
import os
op = os.environ["AUVMAP_VIEW_TOKEN"]
assert status("api/config?token=" + op) == 400, "a token in the URL was not refused"
assert status("api/config", headers={"Authorization": "Bearer " + op}) == 200, "the operator's bearer token"
try:
    urllib.request.urlopen(base.replace("https:", "http:") + "api/config", timeout=5)
    sys.exit("plain HTTP answered")
except Exception:
    pass
print("access: the API needs a session (401), a token in the URL is refused (400), a bearer token works, plain HTTP gets no answer")
PYEOF
# A stuck browser: asks for the event stream and never reads it.
"$PY" - "$URL" > stuck.log 2>&1 <<'PYEOF' &
import os, socket, ssl, sys, time, urllib.parse
u = urllib.parse.urlparse(sys.argv[1])
raw = socket.create_connection((u.hostname, u.port))
raw.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)
s = ssl.create_default_context(cafile="certs/ca.pem").wrap_socket(raw, server_hostname=u.hostname)
s.sendall(("GET /api/events HTTP/1.1\r\nHost: x\r\nAuthorization: Bearer %s\r\n\r\n" % os.environ["AUVMAP_VIEW_TOKEN"]).encode())
time.sleep(120)
PYEOF
(cd "$WEB" && timeout 260 node view_test.mjs "$URL" "$DIR") > view.log 2>&1 || fail "the browser test: $(tail -n 5 view.log)"
cat view.log
wait $listener || fail "no MissionWeights of revision 1 on the domain"
wait $run || fail "the run exited $?"
grep -q "live view $URL" run.log || fail "the launcher did not print the live view's address"
"$PY" - <<'PYEOF' || fail "the weights, the agents or the pace"
import json
seen = json.loads(open("view.json").read())
dds = [json.loads(line) for line in open("weights.out") if line.strip()]
w = dds[-1]
assert w["revision"] == seen["revision"], (w, seen)
drawn = seen["zone"]["polygon"]
got = w["zones"][-1]["polygon"]
assert w["zones"][-1]["kind"] == "high_interest" and len(got) == len(drawn), w
assert all(abs(a - b) < 1e-9 for p, q in zip(got, drawn) for a, b in zip(p, q)), (got, drawn)
for a in (1, 2, 3):
    text = open("run/logs/auvmap-agent-%d.log" % a).read()
    assert "weights revision %d applied" % seen["revision"] in text, "agent %d did not apply the weights" % a
s = json.load(open("run/summary.json"))
print("live view: %.1f frames/s, %d colours drawn, %d markers in place; the area drawn at step %d reached the "
      "agents over DDS (revision %d) and vehicle %d's plan of step %d entered it; the mission ran at %.2fx (paced at 2x) with a stuck "
      "browser connected" % (seen["frames_per_s"], seen["map_colours"], seen["markers"], seen["drawn_at_step"],
                             seen["revision"], seen["entered_by"], seen["entered_at_plan_step"], s["realtime_factor"]))
PYEOF
echo "web view test passed"
