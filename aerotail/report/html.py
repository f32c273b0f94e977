"""The report as one self-contained HTML page.

Every table sits in a box of its own that scrolls sideways when the table is
wider than the text column, so no table is cut off at any window width; the
lines under it (why a column shows a dash, notes) follow the box.  Each
picture is shown at the width of the text column (up to 880 px, its natural
size) and links to its own file, which opens it full size.
"""

from __future__ import annotations

import base64
import hashlib
import html
from urllib.parse import quote

from aerotail.report.blocks import Block, Bullets, Gallery, Heading, Para, Picture, Spans, Table, write_spans

# --------------------------------------------------------------------------- HTML

_CSS = """
body { font: 15px/1.45 system-ui, sans-serif; color: #1d2330; background: #fff; margin: 0 auto;
       max-width: 1200px; padding: 1em 2em 3em; }
h1 { font-size: 1.7em; border-bottom: 2px solid #1d2330; padding-bottom: .2em; }
h2 { font-size: 1.3em; margin-top: 1.8em; border-bottom: 1px solid #c8ccd4; }
h3 { font-size: 1.05em; margin-bottom: .3em; }
nav ol { columns: 2; margin: 0; }
.table-box { overflow-x: auto; max-width: 100%; margin: .5em 0; }
table { border-collapse: collapse; font-variant-numeric: tabular-nums; }
p.table-note { font-size: .88em; color: #4b5563; margin: .2em 0; }
th, td { border: 1px solid #c8ccd4; padding: .25em .6em; text-align: left; vertical-align: top; }
th { background: #eef0f4; }
tr.bad td { background: #fde8e8; }
tr.warn td { background: #fff6e0; }
tr.ok td { background: #eaf6ec; }
tr.muted td { color: #6b7280; }
.flag { font-weight: 700; padding: 0 .3em; border-radius: 3px; white-space: nowrap; }
.flag.ok { color: #17692b; } .flag.warn { color: #8a5a00; background: #fff0c2; }
.flag.bad { color: #fff; background: #b42318; } .flag.muted { color: #6b7280; }
p.warn { border-left: 4px solid #d99a00; padding-left: .6em; }
p.bad { border-left: 4px solid #b42318; padding-left: .6em; }
p.muted { color: #4b5563; font-style: italic; }
code { font-family: ui-monospace, monospace; font-size: .92em; background: #f3f4f6; padding: 0 .2em; }
.gallery { display: flex; flex-wrap: wrap; gap: 1em; }
figure { margin: 0; flex: 1 1 700px; max-width: 880px; }
figure img { display: block; width: 100%; height: auto; border: 1px solid #c8ccd4; }
figcaption { font-size: .9em; color: #4b5563; }
.missing { border: 1px dashed #b42318; padding: .5em; color: #b42318; }
""".strip()

# Counts, for a headless browser to read off <body>: the pictures that
# decoded; the tables cut off (wider than their box where the box does not
# scroll, or a box reaching past the window); how far the page itself is wider
# than the window; the narrowest picture as laid out, in CSS pixels.
_SCRIPT = """
window.addEventListener("load", function () {
  var body = document.body, images = document.images, ok = 0, i;
  for (i = 0; i < images.length; i++) {
    if (images[i].complete && images[i].naturalWidth > 0) { ok += 1; }
  }
  body.dataset.imagesTotal = String(images.length);
  body.dataset.imagesOk = String(ok);
  var page = document.documentElement.clientWidth, tables = document.querySelectorAll("table"), cut = 0;
  for (i = 0; i < tables.length; i++) {
    var box = tables[i].parentElement, overflow = getComputedStyle(box).overflowX;
    var scrolls = overflow === "auto" || overflow === "scroll";
    var fits = tables[i].getBoundingClientRect().width <= box.clientWidth + 0.5;
    if ((!fits && !scrolls) || box.getBoundingClientRect().right > page + 0.5) { cut += 1; }
  }
  body.dataset.tablesTotal = String(tables.length);
  body.dataset.tablesCut = String(cut);
  body.dataset.pageOverflowPx = String(Math.max(0, Math.round(document.documentElement.scrollWidth - page)));
  var shown = document.querySelectorAll("figure img"), narrowest = shown.length ? Infinity : 0;
  for (i = 0; i < shown.length; i++) { narrowest = Math.min(narrowest, shown[i].getBoundingClientRect().width); }
  body.dataset.figureMinWidthPx = String(Math.round(narrowest));
});
""".strip()


def _csp_hash(text: str) -> str:
    return "'sha256-" + base64.b64encode(hashlib.sha256(text.encode("utf-8")).digest()).decode("ascii") + "'"


def _esc(text: str) -> str:
    return html.escape(text, quote=True)


def _html_spans(spans: Spans) -> str:
    return write_spans(spans, link=lambda label, href: f'<a href="{_esc(href)}">{_esc(label)}</a>',
                       flag=lambda span: f'<span class="flag {span.tone}">{_esc(span.text)}</span>',
                       code=lambda text: f"<code>{_esc(text)}</code>", text=_esc)


def _html_block(block: Block) -> str:
    if isinstance(block, Heading):
        anchor = f' id="{_esc(block.anchor)}"' if block.anchor else ""
        return f"<h{block.level}{anchor}>{_esc(block.text)}</h{block.level}>"
    if isinstance(block, Para):
        tone = f' class="{block.tone}"' if block.tone else ""
        return f"<p{tone}>{_html_spans(block.spans)}</p>"
    if isinstance(block, Bullets):
        return "<ul>" + "".join(f"<li>{_html_spans(item)}</li>" for item in block.items) + "</ul>"
    if isinstance(block, Table):
        head = "".join(f"<th>{_esc(h)}</th>" for h in block.header)
        body = []
        for row in block.rows:
            tone = f' class="{row.tone}"' if row.tone else ""
            body.append(f"<tr{tone}>" + "".join(f"<td>{_html_spans(c)}</td>" for c in row.cells) + "</tr>")
        notes = "".join(f'<p class="table-note">{_html_spans(line)}</p>' for line in block.footnotes())
        return (f'<div class="table-box"><table><thead><tr>{head}</tr></thead><tbody>{"".join(body)}'
                f"</tbody></table></div>{notes}")
    figures = []
    for picture in block.pictures:
        if isinstance(picture, Picture):
            uri = f"data:{picture.mime};base64,{base64.b64encode(picture.data).decode('ascii')}"
            href = _esc(quote(picture.href))
            figures.append(f'<figure><a href="{href}" title="open the picture full size">'
                           f'<img src="{uri}" alt="{_esc(picture.caption)}"></a>'
                           f'<figcaption>{_esc(picture.caption)} (<a href="{href}">{_esc(picture.href)}</a>, '
                           "click to enlarge)</figcaption></figure>")
        else:
            where = f" <code>{_esc(picture.path)}</code>" if picture.path else ""
            figures.append(f'<figure><div class="missing">{_esc(picture.caption)}: '
                           f"{_esc(picture.why)}{where}</div></figure>")
    return '<div class="gallery">' + "".join(figures) + "</div>"


def _picture_count(blocks: list[Block]) -> int:
    return sum(isinstance(p, Picture) for b in blocks if isinstance(b, Gallery) for p in b.pictures)


def render_html(blocks: list[Block]) -> str:
    """A self-contained HTML page of the report's blocks."""
    title = next((b.text for b in blocks if isinstance(b, Heading) and b.level == 1), "aerotail study report")
    policy = (f"default-src 'none'; img-src data:; style-src {_csp_hash(_CSS)}; "
              f"script-src {_csp_hash(_SCRIPT)}; base-uri 'none'; form-action 'none'")
    toc = "".join(f'<li><a href="#{_esc(b.anchor)}">{_esc(b.text)}</a></li>'
                  for b in blocks if isinstance(b, Heading) and b.anchor)
    body = []
    for block in blocks:
        body.append(_html_block(block))
        if isinstance(block, Heading) and block.level == 1:
            body.append(f"<nav><ol>{toc}</ol></nav>")
    return "\n".join([
        "<!DOCTYPE html>",
        '<html lang="en">',
        "<head>",
        '<meta charset="utf-8">',
        f'<meta http-equiv="Content-Security-Policy" content="{_esc(policy)}">',
        '<meta name="viewport" content="width=device-width, initial-scale=1">',
        f"<title>{_esc(title)}</title>",
        f"<style>{_CSS}</style>",
        "</head>",
        f'<body data-images-expected="{_picture_count(blocks)}">',
        *body,
        f"<script>{_SCRIPT}</script>",
        "</body>",
        "</html>",
        "",
    ])


