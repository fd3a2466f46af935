"""Check that a built documentation site loads nothing from outside itself.

Usage: python scripts/check_site.py [SITE_DIR]   (default: site/; exit 1 naming each reference)

What a browser fetches by itself when it opens a page: ``<script src>``, ``<link href>``
(stylesheets, fonts, icons), ``<img>``/``<iframe>``/``<source>``/``<video>``/``<audio>``
``src``, and ``url(...)`` / ``@import`` in inline or linked CSS. Each must be a path inside
the site, not ``http://``, ``https://`` or ``//host``. A page with a Mermaid diagram is
refused too: Material's JavaScript would fetch Mermaid from a CDN to draw it. Links a reader
clicks (``<a href>``) are not fetched and not checked.
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

EXTERNAL = r"(?:[a-zA-Z][a-zA-Z0-9+.-]*:)?//"
"""A URL with a scheme and host, or protocol-relative (``//host``); ``data:`` is local."""

FETCHED = [
    re.compile(r"<script\b[^>]*\bsrc\s*=\s*[\"']?(" + EXTERNAL + r"[^\"'\s>]*)", re.I),
    re.compile(r"<link\b[^>]*\bhref\s*=\s*[\"']?(" + EXTERNAL + r"[^\"'\s>]*)", re.I),
    re.compile(
        r"<(?:img|iframe|source|video|audio|embed)\b[^>]*\b(?:src|srcset)\s*=\s*[\"']?("
        + EXTERNAL
        + r"[^\"'\s>]*)",
        re.I,
    ),
    re.compile(r"url\(\s*[\"']?(" + EXTERNAL + r"[^\"')\s]*)", re.I),
    re.compile(r"@import\s+[\"'](" + EXTERNAL + r"[^\"']*)", re.I),
]
MERMAID = re.compile(r"class=\"[^\"]*\bmermaid\b", re.I)


def external_references(text: str) -> list[str]:
    """Every URL outside the site that a browser would fetch for this HTML or CSS text."""
    found = [url for pattern in FETCHED for url in pattern.findall(text)]
    if MERMAID.search(text):
        found.append("a Mermaid diagram (its script comes from a CDN)")
    return found


def check_site(site: Path) -> list[str]:
    """``file: reference`` for each outside reference in the site's HTML and CSS files."""
    problems = []
    for path in sorted(site.rglob("*")):
        if path.suffix in {".html", ".css"}:
            for url in external_references(path.read_text(encoding="utf-8")):
                problems.append(f"{path.relative_to(site)}: {url}")
    return problems


def main() -> int:
    """Check the site directory named on the command line (default ``site``)."""
    site = Path(sys.argv[1] if len(sys.argv) > 1 else "site")
    if not (site / "index.html").is_file():
        print(f"{site}: no index.html; build the site first (make docs)")
        return 1
    problems = check_site(site)
    for line in problems:
        print(f"{line}: fetched from outside the site")
    pages = sum(1 for _ in site.rglob("*.html"))
    if not problems:
        print(f"{site}: {pages} pages, every script, style sheet, font and image is local")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
