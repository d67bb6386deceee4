#!/usr/bin/env bash
# Render a sample report's PDF pages to PNG for a visual check of the layout (not run as a test).
#
#   bench/render_report_pages.sh [OUT_DIR] [DATA_DIR]
#
# Builds the report for the example site (data/sites/example.toml) from the design basis in
# DATA_DIR (default data/; needs laws.json, i.e. after `embank-design fit`), writes
# OUT_DIR/report.{html,pdf} and OUT_DIR/page-N.png (pdftoppm, 80 dpi), and prints the page count.
# Look at the PNGs: title block and verdict on page 1, no clipped tables or figures, page numbers.
set -euo pipefail
cd "$(dirname "$0")/.."
out="${1:-out/report-pages}"
data="${2:-data}"
command -v pdftoppm >/dev/null || { echo "pdftoppm not found: apt-get install poppler-utils" >&2; exit 1; }
embank-design report --site data/sites/example.toml --format both --data-dir "$data" --out "$out"
rm -f "$out"/page-*.png
pdftoppm -r 80 -png "$out/report.pdf" "$out/page"
pdfinfo "$out/report.pdf" | grep Pages
ls "$out"/page-*.png
