#!/bin/sh
# Install the Debian packages anguilla needs (build, tests, plots, HDF5 files,
# the Python package and its tests and examples: docs/python.md, NLopt for
# anguilla optimize, OpenMPI for build/anguilla-mpi, the viewer's three.js,
# Chromium and ffmpeg), when missing;
# with --reliability also those of make valgrind and make fuzz (clang with its
# libFuzzer runtime, valgrind; make sanitize needs only gcc).
set -e
PKGS="build-essential pkg-config libyaml-dev libgsl-dev libcmocka-dev gnuplot-nox libhdf5-dev
      python3 python3-cffi python3-numpy python3-pytest python3-h5py python3-scipy
      python3-matplotlib python3-setuptools python3-pip python3-venv"
# anguilla optimize (NLopt), build/anguilla-mpi (OpenMPI)
PKGS="$PKGS libnlopt-dev libopenmpi-dev openmpi-bin"
# anguilla view: three.js (vendored into the page at build time), its browser
# tests and videos (headless Chromium driven by selenium, ffmpeg)
PKGS="$PKGS libjs-three chromium chromium-driver python3-selenium ffmpeg"
if [ "${1:-}" = "--reliability" ]; then PKGS="$PKGS clang libclang-rt-dev valgrind"; fi
missing=""
for p in $PKGS; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing="$missing $p"
done
if [ -n "$missing" ]; then
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO=sudo
  $SUDO apt-get update -q
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -q $missing
fi
