"""MkDocs hooks of the documentation site (``hooks:`` in mkdocs.yml).

The docstrings cross-reference in Sphinx roles (``:func:`run```, ``:class:`~a.b.C```),
which mkdocstrings renders as written; on the Python API page they read as plain code:
the role dropped, and a ``~`` target shortened to its last name, as Sphinx shows it.
"""

from __future__ import annotations

import re
from typing import Any

ROLE = re.compile(r":(?:class|func|mod|data|attr|meth|exc|obj):<code>(~?)([^<]*)</code>")


def plain_roles(html: str) -> str:
    """``html`` with each rendered Sphinx role as plain ``<code>``."""
    return ROLE.sub(lambda m: f"<code>{m[2].rsplit('.', 1)[-1] if m[1] else m[2]}</code>", html)


def on_page_content(html: str, **_: Any) -> str:
    """MkDocs event: a page's HTML after Markdown (and mkdocstrings) rendered it."""
    return plain_roles(html)
