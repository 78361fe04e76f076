#!/usr/bin/env bash
# Builds the Debian package, unpacks it into a scratch root (no dpkg -i: the machine is left as
# it was) and runs the installed program from there, far from the source and build trees.
# usage: package_test.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$(cd "$1" && pwd)
source=$(cd "$2" && pwd)
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
fail() { echo "package test: $*" >&2; exit 1; }

(cd "$scratch" && cpack --config "$build/CPackConfig.cmake" -G DEB -B "$scratch/out" >cpack.log) ||
  { cat "$scratch/cpack.log" >&2; fail "cpack failed"; }
deb=$(ls "$scratch"/out/ballplate_*.deb)
echo "package: $(basename "$deb"), $(du -k "$deb" | cut -f1) KiB"

# The dependencies come from the program's own libraries (dpkg-shlibdeps), not a hand list.
depends=$(dpkg-deb -f "$deb" Depends)
echo "Depends: $depends"
for lib in libopencv-calib3d libopencv-contrib libopencv-videoio libqt5widgets5 libqt5charts5 libqt5svg5; do
  grep -q "$lib" <<<"$depends" || fail "Depends lacks $lib"
done
[ "$(dpkg-deb -f "$deb" Recommends)" = "avrdude" ] || fail "avrdude is not recommended"

root="$scratch/root"
dpkg-deb -x "$deb" "$root"
for f in usr/bin/ballplate usr/share/applications/ballplate.desktop \
  usr/share/icons/hicolor/scalable/apps/ballplate.svg usr/share/ballplate/calib/rig.json \
  usr/share/ballplate/calib/plate_board.json usr/share/ballplate/calib/twin_camera.yml \
  usr/share/ballplate/assets/plate_sticker.png usr/share/ballplate/firmware/ballplate_firmware.hex \
  usr/share/doc/ballplate/LICENSE; do
  [ -f "$root/$f" ] || fail "the package lacks /$f"
done
desktop-file-validate "$root/usr/share/applications/ballplate.desktop" ||
  fail "the desktop entry is not valid"

# Run from an empty folder with an empty home: the program must find its data in the package.
home="$scratch/home"
mkdir -p "$home" "$scratch/cwd"
cd "$scratch/cwd"
run() { env -i HOME="$home" PATH=/usr/bin:/bin "$root/usr/bin/ballplate" "$@"; }
run --help | grep -q "usage: ballplate" || fail "--help printed no usage"
paths=$(run paths)
grep -q "\"program_data\": \"$root/usr/share/ballplate\"" <<<"$paths" || fail "data not found in the package: $paths"
grep -q "\"user_data\": \"$home/.local/share/ballplate\"" <<<"$paths" || fail "user data not under XDG: $paths"
grep -qF -e "$source" -e "$build" <<<"$paths" && fail "the installed program reads the build or source tree: $paths"
sim=$(run sim --scenario step)
grep -q '"fell": false' <<<"$sim" || fail "the installed program's step let the ball fall: $sim"
grep -q '"settling_s": [0-9]' <<<"$sim" || fail "the installed program's step did not settle: $sim"
# Nothing was written into the installed tree.
changed=$(find "$root" -newer "$deb" -type f | wc -l)
[ "$changed" -eq 0 ] || fail "$changed files changed in the install tree"
echo "package test: installed program ran --help, paths and sim --scenario step from $root"
