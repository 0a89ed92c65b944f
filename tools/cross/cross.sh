#!/bin/sh
# cross.sh ROOT ARCH [CTEST ARGS...]: builds auvmap for ARCH (arm64) with
# Debian's cross compiler against a separate ARCH Debian root, then runs
# the unit tests under qemu-user. Called by `./auvmap cross arm64`, which
# has installed the host's packages first.
#
# The root (build/cross-arm64/root) is made once with debootstrap from
# Debian's archive and kept: only the packages the build links are
# unpacked into it (debootstrap's first stage, then dpkg-deb -x); nothing
# in it is configured or run, except the test programs under qemu-user.
# Several -dev packages (yaml-cpp, NetCDF, glog) cannot be installed for
# two architectures at once, which is why the root is separate.
set -eu

ROOT=$1
ARCH=$2
shift 2

case "$ARCH" in
  arm64) TRIPLET=aarch64-linux-gnu; TOOLCHAIN="$ROOT/cmake/toolchains/aarch64-linux-gnu.cmake"; QEMU=qemu-aarch64 ;;
  *) printf 'auvmap: cross ARCH = %s: must be arm64\n' "$ARCH" >&2; exit 2 ;;
esac

SUITE=bookworm
MIRROR=${AUVMAP_DEBIAN_MIRROR:-http://deb.debian.org/debian}
# What the target build links and its tests use, as ARCH packages.
TARGET_PACKAGES="libc6-dev libstdc++-12-dev libfastrtps-dev libfastcdr-dev libeigen3-dev libceres-dev
  libspdlog-dev libyaml-cpp-dev libcli11-dev libsqlite3-dev libnetcdf-dev libcpp-httplib-dev libssl-dev
  nlohmann-json3-dev libgeographiclib-dev libgtest-dev libgmock-dev"

DIR="$ROOT/build/cross-$ARCH"
SYSROOT="$DIR/root"
BUILD="$DIR/build"
STAMP="$SYSROOT/.auvmap-root"
SONAMES="$DIR/root-sonames.txt"
PACKAGES_OUT="$DIR/packages"
say() { printf 'auvmap: cross %s: %s\n' "$ARCH" "$*" >&2; }
started=$(date +%s)

want=$(printf 'v4 %s %s %s\n' "$SUITE" "$MIRROR" "$TARGET_PACKAGES" | tr -s ' \n' ' ')
if [ ! -f "$STAMP" ] || [ "$(cat "$STAMP")" != "$want" ]; then
  say "making the $ARCH Debian root ($SUITE from $MIRROR) in $SYSROOT"
  rm -rf "$SYSROOT"
  mkdir -p "$DIR"
  include=$(printf '%s' "$TARGET_PACKAGES" | tr -s ' \n' ',' | sed 's/,$//')
  # First stage only: downloads the packages and their dependencies and
  # unpacks the essential ones; the second stage would run ARCH programs.
  debootstrap --arch="$ARCH" --foreign --variant=minbase --include="$include" "$SUITE" "$SYSROOT" "$MIRROR" \
    > "$DIR/debootstrap.log" 2>&1 || { say "debootstrap failed; see $DIR/debootstrap.log"; tail -n 5 "$DIR/debootstrap.log" >&2; exit 1; }
  # Unpack every package, and note which package ships each shared
  # library (soname, package, version) for the packages' dependencies.
  : > "$SONAMES.new"
  for deb in "$SYSROOT"/var/cache/apt/archives/*.deb; do
    dpkg-deb -x "$deb" "$SYSROOT"
    pkg=$(dpkg-deb -f "$deb" Package)
    ver=$(dpkg-deb -f "$deb" Version)
    dpkg-deb -c "$deb" | sed -n 's#^[^.]* \./\(usr/\)\{0,1\}lib/\([^ ]*/\)\{0,1\}\([^/ ]*\.so\.[0-9][^/ ]*\)\( -> .*\)\{0,1\}$#\3#p' |
      while read -r so; do printf '%s %s %s\n' "$so" "$pkg" "$ver"; done >> "$SONAMES.new"
  done
  mv "$SONAMES.new" "$SONAMES"
  # Absolute symbolic links (libz.so -> /lib/...) would point into the
  # host: make them relative inside the root.
  find "$SYSROOT/usr" "$SYSROOT/etc" -type l -lname '/*' | while read -r link; do
    target=$(readlink "$link")
    ln -sfn "$(realpath -m --relative-to="$(dirname "$link")" "$SYSROOT$target")" "$link"
  done
  # Debian's CMake package files name their files by absolute paths
  # (_IMPORT_PREFIX "/usr", "/usr/lib/...so"): make them paths in the root.
  find "$SYSROOT/usr/lib/$TRIPLET/cmake" "$SYSROOT/usr/lib/cmake" "$SYSROOT/usr/share/cmake" -name '*.cmake' \
    -exec grep -l '["; ]/usr' {} + 2>/dev/null | while read -r f; do
    # shellcheck disable=SC2016 # ${CMAKE_SYSROOT} is for CMake, not the shell
    sed -i 's#\(["; ]\)/usr\([/"]\)#\1${CMAKE_SYSROOT}/usr\2#g' "$f"
  done
  # The BLAS and LAPACK names are set by update-alternatives when the
  # packages are configured; point them at the reference implementations.
  lib="$SYSROOT/usr/lib/$TRIPLET"
  for name in blas lapack; do
    for so in so so.3; do
      [ -e "$lib/lib$name.$so" ] || ln -sfn "$name/lib$name.$so" "$lib/lib$name.$so"
    done
  done
  rm -rf "$SYSROOT/var/cache/apt/archives"/*.deb
  printf '%s' "$want" > "$STAMP"
  say "root ready: $(du -sh "$SYSROOT" | cut -f1), $(($(date +%s) - started)) s"
fi

rooted=$(date +%s)
if [ ! -f "$BUILD/build.ninja" ]; then
  cmake -S "$ROOT" -B "$BUILD" -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_TOOLCHAIN_FILE="$TOOLCHAIN" \
    -DAUVMAP_SYSROOT="$SYSROOT" -DAUVMAP_BUILD_TESTS=ON -DAUVMAP_BUILD_BENCHMARKS=OFF \
    -DAUVMAP_WARNINGS_AS_ERRORS="${AUVMAP_WERROR:-OFF}" > "$DIR/configure.log" 2>&1 \
    || { say "configure failed; see $DIR/configure.log"; tail -n 20 "$DIR/configure.log" >&2; exit 1; }
fi
cmake --build "$BUILD" -- -j"$(nproc)"
built=$(date +%s)

for bin in agent/app/auvmap-agent fieldserver/app/auvmap-fieldserver simulator/app/auvmap-sim tools/auvmap-tool; do
  [ -f "$BUILD/$bin" ] && say "$(file -b "$BUILD/$bin" | cut -d, -f1-2): $bin"
done
# Every unit test, each under qemu-user with the root as its library
# prefix (the toolchain file sets CMake's emulator), but one: qemu-user 7.2
# refuses the IP_MULTICAST_IF socket option, so Fast DDS's UDP transport
# opens no socket and two participants never meet. The DDS types'
# serialisation is tested; the middleware between processes is tested
# natively by `./auvmap test`.
say "skipped under $QEMU: Participant.KeepAllSamplesArriveInOrderAndTheClockWaitsForLateJoiners (UDP transport)"
ctest --test-dir "$BUILD" -j"$(nproc)" --output-on-failure --timeout 600 \
  -E '^Participant\.KeepAllSamplesArriveInOrderAndTheClockWaitsForLateJoiners$' "$@"
tested=$(date +%s)

# The ARCH packages for the vehicle computers. dpkg-shlibdeps needs the
# target's installed-package database, which the root has not got: each
# binary's dependencies are the packages that ship the shared libraries it
# names (readelf), at least at the root's versions.
# depends_of BINARY... [-- EXTRA...]: one Depends field for the binaries,
# with the extra packages.
depends_of() {
  deps=""
  while [ $# -gt 0 ] && [ "$1" != -- ]; do
    for so in $(aarch64-linux-gnu-readelf -d "$BUILD/$1" | sed -n 's/.*(NEEDED).*\[\(.*\)\]/\1/p'); do
      # Every package that ships it (BLAS and LAPACK come from several) as
      # alternatives.
      alts=$(grep "^$so " "$SONAMES" | while read -r _ pkg ver; do
        printf '%s (>= %s)\n' "$pkg" "$(printf '%s' "$ver" | sed 's/-[^-]*$//')"
      done | sort -u | paste -sd'|' - | sed 's/|/ | /g')
      [ -n "$alts" ] || { say "no package in the root ships $so (needed by $1)"; return 1; }
      deps="$deps$alts
"
    done
    shift
  done
  [ $# -gt 0 ] && shift
  for extra in "$@"; do deps="$deps$extra
"; done
  printf '%s' "$deps" | sort -u | paste -sd, - | sed 's/,/, /g'
}
agent_deps=$(depends_of agent/app/auvmap-agent)
shore_deps=$(depends_of fieldserver/app/auvmap-fieldserver tools/auvmap-tool -- openssl python3)
sim_deps=$(depends_of simulator/app/auvmap-sim)
rm -rf "$PACKAGES_OUT"
cpack --config "$BUILD/CPackConfig.cmake" -G DEB -B "$PACKAGES_OUT" \
  -D CPACK_DEBIAN_PACKAGE_ARCHITECTURE="$ARCH" -D CPACK_DEBIAN_PACKAGE_SHLIBDEPS=OFF \
  -D CPACK_DEBIAN_AGENT_PACKAGE_DEPENDS="$agent_deps" \
  -D CPACK_DEBIAN_SHORE_PACKAGE_DEPENDS="$shore_deps" \
  -D CPACK_DEBIAN_SIM_PACKAGE_DEPENDS="$sim_deps" > "$DIR/cpack.log" 2>&1 \
  || { say "cpack failed; see $DIR/cpack.log"; tail -n 20 "$DIR/cpack.log" >&2; exit 1; }
rm -rf "$PACKAGES_OUT/_CPack_Packages"
for deb in "$PACKAGES_OUT"/*.deb; do say "package $(basename "$deb"): $(dpkg-deb -f "$deb" Architecture), depends: $(dpkg-deb -f "$deb" Depends)"; done
lintian --tag-display-limit 0 "$PACKAGES_OUT"/*.deb 2>&1 | grep -v 'running with root privileges' || true
packaged=$(date +%s)
say "root $((rooted - started)) s, build $((built - rooted)) s, unit tests under $QEMU $((tested - built)) s, packages $((packaged - tested)) s"
