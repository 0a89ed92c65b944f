#!/bin/sh
# The Debian packages: built by CPack from this build tree, checked by
# lintian (no error, no warning), unpacked into an empty root, their systemd units checked by
# systemd-analyze verify against that root, and a short mission run from
# the installed files only (the launcher finds the processes, the
# scenario its vehicle files and the plot script where the packages put
# them).
set -u
BUILD=$1
SRC=$2
. "$SRC/tests/lib.sh"
D=${AUVMAP_TEST_DOMAIN:-124}
cpack --config "$BUILD/CPackConfig.cmake" -G DEB -B pkgs > cpack.log 2>&1 || fail "cpack: $(tail -n 5 cpack.log)"
for p in common agent shore sim; do
  ls pkgs/auvmap-${p}_*.deb > /dev/null 2>&1 || fail "no auvmap-$p package"
done
dpkg-deb -f pkgs/auvmap-agent_*.deb Depends | grep -q 'auvmap-common (= ' || fail "the agent does not depend on auvmap-common"
dpkg-deb -f pkgs/auvmap-agent_*.deb Depends | grep -q 'libfastrtps2.9' || fail "the agent does not depend on Fast DDS's runtime"
# lintian as root warns that it runs as root; any error or warning counts.
lintian --tag-display-limit 0 pkgs/*.deb > lintian.log 2>&1
grep -E '^[EWX]:' lintian.log && fail "lintian: $(grep -E '^[EWX]:' lintian.log | head -n 5)"

mkdir root
for f in pkgs/*.deb; do dpkg-deb -x "$f" root || fail "dpkg-deb -x $f"; done
for f in usr/bin/auvmap-agent usr/bin/auvmap-fieldserver usr/bin/auvmap-sim usr/bin/auvmap-tool usr/bin/auvmap \
         usr/share/auvmap/scenarios/vortex.yaml usr/share/auvmap/vehicles/remus100.yaml usr/share/auvmap/deploy/dds-unicast.xml \
         usr/share/auvmap/examples/auvmap.env usr/lib/sysusers.d/auvmap.conf usr/share/auvmap/auvmap_plot.py \
         usr/share/man/man1/auvmap-agent.1.gz usr/share/man/man1/auvmap.1.gz \
         usr/lib/systemd/system/auvmap-agent@.service usr/lib/systemd/system/auvmap-fieldserver.service \
         usr/lib/systemd/system/auvmap-sim.service; do
  [ -e "root/$f" ] || fail "the packages do not install $f"
done
# systemd-analyze verify needs the targets the units name: the host's, copied
# beside the packages' units (merged /usr, as Debian 12 has it).
ln -s usr/lib root/lib
cp -a -n /usr/lib/systemd/system/. root/usr/lib/systemd/system/
for u in auvmap-agent@.service auvmap-fieldserver.service auvmap-sim.service; do
  systemd-analyze verify --root="$DIR/root" "root/usr/lib/systemd/system/$u" > verify.log 2>&1 || fail "systemd-analyze verify $u: $(cat verify.log)"
  [ -s verify.log ] && fail "systemd-analyze verify $u warns: $(cat verify.log)"
done

# A mission from the installed files only.
timeout 120 root/usr/bin/auvmap run root/usr/share/auvmap/scenarios/vortex.yaml --planner lawnmower --agents 2 \
  --duration 20 --domain "$D" --out run --no-progress 2> run.log || fail "the installed run exited $?"
"$PY" - "$SRC" "$BUILD" <<'PYEOF' || fail "the installed run"
import json, sys
src, build = sys.argv[1:3]
s = json.load(open("run/summary.json"))
assert s["measurements"]["fieldserver"] == s["measurements"]["taken_total"] > 0, s["measurements"]
assert len(set(s["map_checksums"].values())) == 1, s["map_checksums"]
for p in s["processes"]:
    assert p.get("exit_status", 0) == 0, p
text = json.dumps(s)
assert src not in text and build not in text, "the run used files of the source or build tree"
print("installed run: %d measurements everywhere, checksum %s" % (s["measurements"]["taken_total"], s["map_checksums"]["fieldserver"]))
PYEOF
[ -f run/information.png ] || fail "the installed plot script did not plot"
echo "install test passed: $(cd pkgs && ls ./*.deb | tr '\n' ' ')"
