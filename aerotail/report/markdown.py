"""The report's Markdown twin."""

from __future__ import annotations

from urllib.parse import quote

from aerotail.report.blocks import Block, Bullets, Heading, Para, Picture, Spans, Table, write_spans

# --------------------------------------------------------------------------- Markdown

_MD_SPECIAL = str.maketrans({"\\": "\\\\", "`": "\\`", "*": "\\*", "[": "\\[", "]": "\\]", "|": "\\|",
                             "<": "&lt;", ">": "&gt;", "&": "&amp;", "\n": " ", "\r": " "})


def _md_text(text: str) -> str:
    return text.translate(_MD_SPECIAL)


def _md_code(text: str) -> str:
    text = text.replace("\n", " ").replace("|", "\\|")
    fence = "``" if "`" in text else "`"
    return f"{fence} {text} {fence}" if fence == "``" else f"`{text}`"


def _md_flag(span) -> str:
    # Plain when all is well, bold when it needs a look, capitals when it failed.
    text = _md_text(span.text)
    return {"bad": f"**{text.upper()}**", "warn": f"**{text}**"}.get(span.tone, text)


def _md_spans(spans: Spans) -> str:
    return write_spans(spans, link=lambda label, href: f"[{_md_text(label)}]({href})", flag=_md_flag,
                       code=_md_code, text=_md_text)


def _md_block(block: Block) -> str:
    if isinstance(block, Heading):
        # The explicit anchor makes the section links (#gears) work whatever
        # slugs a Markdown viewer derives from the titles.
        anchor = f'<a id="{block.anchor}"></a>\n\n' if block.anchor else ""
        return anchor + "#" * block.level + " " + _md_text(block.text)
    if isinstance(block, Para):
        return ("> " if block.tone in ("warn", "bad") else "") + _md_spans(block.spans)
    if isinstance(block, Bullets):
        return "\n".join("- " + _md_spans(item) for item in block.items)
    if isinstance(block, Table):
        lines = ["| " + " | ".join(_md_text(h) for h in block.header) + " |",
                 "|" + "---|" * len(block.header)]
        for row in block.rows:
            lines.append("| " + " | ".join(_md_spans(c) or " " for c in row.cells) + " |")
        notes = "\n".join("*" + _md_spans(line) + "*  " for line in block.footnotes())
        return "\n".join(lines) + ("\n\n" + notes.rstrip() if notes else "")
    lines = []
    for picture in block.pictures:
        if isinstance(picture, Picture):
            href = quote(picture.href)
            lines.append(f"[![{_md_text(picture.caption)}]({href})]({href})  \n*{_md_text(picture.caption)}*")
        else:
            where = f" {_md_code(picture.path)}" if picture.path else ""
            lines.append(f"**MISSING** {_md_text(picture.caption)}: {_md_text(picture.why)}{where}")
    return "\n\n".join(lines)


def render_markdown(blocks: list[Block]) -> str:
    """The report's blocks as GitHub Markdown, pictures referenced by relative path."""
    return "\n\n".join(_md_block(block) for block in blocks) + "\n"


