#!/usr/bin/env bash
# Writes docs/gallery.md and docs/gallery/: for every built-in scenario,
# its still (the default iso view, 1200x800, the default --print-width)
# and one frame (960x540) at 60 % of its duration.
#
#   bash docs/gallery.sh
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --quiet
bin=target/release/quadframe
out=docs/gallery
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
rm -rf "$out"
mkdir -p "$out"
{
    echo "# Gallery"
    echo
    echo "One still and one frame of every built-in scenario, as"
    echo "\`bash docs/gallery.sh\` makes them: the still with"
    echo "\`--still NAME.png --still-size 1200x800\`, the frame with"
    echo "\`--frames --size 960x540\` at 60 % of the run. Both at the default"
    echo "\`--print-width 8.5cm\`: printed one column wide, their text is"
    echo "at print size."
    echo
} > "$tmp/gallery.md"
"$bin" --list-scenarios | while read -r name description; do
    duration=$(awk -F'=' '/^duration/ {print $2+0; exit}' "scenarios/$name.toml")
    at=$(python3 -c "print(round(0.6 * $duration, 3))")
    "$bin" -q --scenario "$name" --still "$out/$name-still.png" --still-size 1200x800
    "$bin" -q --scenario "$name" --end "$at" --start "$at" --frames "$tmp/$name" --size 960x540
    last=$(find "$tmp/$name" -name 'frame_*.png' | sort | tail -1)
    cp "$last" "$out/$name-frame.png"
    {
        echo "## \`$name\`"
        echo
        echo "$description"
        echo
        echo "![$name, still](gallery/$name-still.png)"
        echo
        echo "![$name, frame at t = $at s](gallery/$name-frame.png)"
        echo
    } >> "$tmp/gallery.md"
done
mv "$tmp/gallery.md" docs/gallery.md
echo "docs/gallery.md: $(find "$out" -name '*.png' | wc -l) pictures"
