#!/bin/sh
# The viewer's screenshots of docs (README.md, docs/examples.md): each paper
# example run with --view into out/view/NAME, then one PNG of its page by
# `anguilla view --screenshot` into docs/figures/view/NAME.png.
# ANGUILLA: the program (default build/anguilla).  Needs chromium,
# chromium-driver, python3-selenium (scripts/install-deps.sh).
set -e
cd "$(dirname "$0")/.."
A=${ANGUILLA:-build/anguilla}
FIG=docs/figures/view
mkdir -p "$FIG"
# NAME  time  field  camera
while read -r name at field camera; do
  "$A" run "examples/$name.yaml" -o "out/view/$name" --view --quiet
  "$A" view "out/view/$name" --quiet --screenshot "$FIG/$name.png" --size 960x540 \
    --at "$at" --field "$field" --camera "$camera"
  echo "$FIG/$name.png"
done <<LIST
propulsion 6 M3 follow
turning 8 M3 orbit
submergence 5 M2 follow
spiral 10 power follow
LIST
