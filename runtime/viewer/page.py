"""One self-contained HTML page from traces: the assets inlined, the records embedded.

The records go into the page as they are in the file (the script turns them into
columns), so the live feed, which sends the same records one by one, shares every line
of the script's model.  Only the link graph's layout is computed here, by
`bndsl.graph_layout`, the same placement `bnc graph` draws.
"""

from __future__ import annotations

import json
from importlib import resources
from typing import Any, Iterable, Mapping

from bndsl.graph_layout import layered_layout
from bndsl.linkgraph import EBN_LINK_MEANINGS
from bndsl.runtime.trace_read import LoadedTrace


def asset(name: str) -> str:
    return resources.files("bndsl.runtime.viewer").joinpath("assets", name).read_text(encoding="utf-8")


def layout_json(header: Mapping[str, Any]) -> dict[str, Any]:
    return layered_layout(header["network"]).as_json()


def build_page(data: Mapping[str, Any], title: str) -> str:
    """The page with ``data`` (``traces`` and optionally ``live``) embedded."""
    text = json.dumps({**data, "ebn_links": EBN_LINK_MEANINGS}, allow_nan=False, separators=(",", ":"))
    # inside <script>, "</" could close the element and "<!--" open a comment; "<" only
    # occurs inside JSON strings, where "\u003c" means the same
    text = text.replace("<", "\\u003c")
    page = asset("page.html")
    for key, value in (("__STYLE__", asset("viewer.css")), ("__SCRIPT__", asset("viewer.js")),
                       ("__TITLE__", _escape(title))):
        page = page.replace(key, value, 1)
    return page.replace("__DATA__", text, 1)


def trace_page(traces: Iterable[LoadedTrace]) -> str:
    items = []
    for trace in traces:
        header = trace.header
        records = trace.records if trace.records and trace.records[0].get("record") == "header" else [header, *trace.records]
        items.append({"name": trace.name, "records": records, "layout": layout_json(header)})
    title = ", ".join(item["name"] for item in items)
    return build_page({"traces": items, "live": None}, title)


def live_page(header: Mapping[str, Any], events: str) -> str:
    return build_page({"traces": [], "live": {"events": events, "layout": layout_json(header)}},
                      f"live run of {header['network'].get('network', '')}")


def _escape(text: str) -> str:
    return text.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")
