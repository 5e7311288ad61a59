#!/usr/bin/env bash
# Builds the Debian package from a finished build, unpacks it into a scratch
# root with dpkg -x and runs the installed CLI from there.
set -euo pipefail
build_dir="$1"
scratch="$build_dir/package_test"
rm -rf "$scratch"
mkdir -p "$scratch/out" "$scratch/root"
(cd "$build_dir" && cpack -G DEB -B "$scratch/out" >"$scratch/cpack.log" 2>&1) || {
  cat "$scratch/cpack.log"; exit 1; }
deb=$(ls "$scratch"/out/skeltrack_*_amd64.deb)
echo "package: $(basename "$deb")"
dpkg-deb -f "$deb" Depends | tr ',' '\n' | sed 's/^ */  depends: /' | head -n 40
dpkg -x "$deb" "$scratch/root"
test -x "$scratch/root/usr/bin/skeltrack"
test -f "$scratch/root/usr/share/applications/skeltrack-studio.desktop"
test -f "$scratch/root/usr/share/icons/hicolor/scalable/apps/skeltrack.svg"
test -d "$scratch/root/usr/share/skeltrack"
version=$("$scratch/root/usr/bin/skeltrack" --version)
echo "$version"
case "$version" in
  "skeltrack "[0-9]*) ;;
  *) echo "unexpected --version output: $version" >&2; exit 1 ;;
esac
if [ -e "$scratch/root/usr/bin/skeltrack-studio" ]; then
  echo "studio installed"
fi
