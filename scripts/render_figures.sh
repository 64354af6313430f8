#!/usr/bin/env bash
# Builds the figures an engineer reads first and renders each SVG to PNG, to be looked at (an
# SVG's text can be right and the picture still wrong: a legend over a curve, a label cut off).
#
#   scripts/render_figures.sh            # everything into target/figures/
#
# Writes target/figures/<group>/*.svg and a .png beside each:
#   pile_press/     the pile-press example's figures: Figs. 4–17 and 20–25, the Bode plot
#   two_mass_modes/ the two-mass chain's Bode plot (docs/analysis.md)
#   studies/        the heat maps and line charts of docs/studies/*.toml, redrawn from the
#                   committed results docs/studies/*.csv (no case is run)
#
# PNGs by rsvg-convert (Debian: apt-get install -y librsvg2-bin), else by headless Chromium.
# Not part of CI: run it after changing a figure, and look at the PNGs.
set -euo pipefail
cd "$(dirname "$0")/.."
out=target/figures
mkdir -p "$out"

cargo run --release --example pile_press -- --out "$out/pile_press" --force > "$out/pile_press.log"
cargo run --release --example two_mass_modes -- "$out/two_mass_modes" > "$out/two_mass_modes.log"
cargo run --release --example study_figures -- "$out/studies" > "$out/studies.log"

render() {
    local svg=$1 png=${1%.svg}.png
    if command -v rsvg-convert > /dev/null; then
        rsvg-convert --background-color=white "$svg" -o "$png"
    elif command -v chromium > /dev/null; then
        local size
        size=$(sed -n 's/^<svg width="\([0-9]*\)" height="\([0-9]*\)".*/\1,\2/p' "$svg" | head -1)
        chromium --headless --no-sandbox --disable-gpu --hide-scrollbars \
            --window-size="${size:-900,900}" --screenshot="$png" "file://$PWD/$svg" 2> /dev/null
    else
        echo "neither rsvg-convert nor chromium found: apt-get install -y librsvg2-bin" >&2
        exit 1
    fi
}

count=0
for svg in "$out"/*/*.svg; do
    render "$svg"
    count=$((count + 1))
done
echo "rendered $count figures to PNG under $out/"
