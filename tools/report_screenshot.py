"""Render a report.html to a PNG of its first page, for the README.

    python3 tools/report_screenshot.py results/nominal/report.html docs/images/report.png

A maintainer's tool, not part of the package: it needs `pip install weasyprint pypdfium2`
(WeasyPrint lays out the HTML and CSS, pypdfium2 rasterises the page).
"""

from __future__ import annotations

import sys


def main(src: str, dst: str, scale: float = 1.4) -> None:
    import pypdfium2
    from weasyprint import CSS, HTML
    pdf = HTML(filename=src).write_pdf(stylesheets=[CSS(string="@page { size: 1100px 1500px; margin: 12px }")])
    page = pypdfium2.PdfDocument(pdf)[0]
    page.render(scale=scale).to_pil().save(dst)
    print(f"wrote {dst}")


if __name__ == "__main__":
    main(*sys.argv[1:3])
