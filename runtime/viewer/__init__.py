"""The browser viewer of traces (`bnc view`), its live feed (`bnc run --view`) and its
static frames (`bnc view --frame`).

`page` writes one self-contained HTML file from hand-written assets (``assets/``: the
page, its stylesheet and script; no library, nothing fetched), `live` serves that page
on 127.0.0.1 and streams a running trace to it as server-sent events, `frame` draws the
graph and world panels of one tick with matplotlib.
"""
