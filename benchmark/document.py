"""A report as a list of blocks, rendered to Markdown and to self-contained HTML."""

from __future__ import annotations

import base64
import html
import os
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

__all__ = ["Report", "compact_png", "inline_markdown"]


def compact_png(path: str | os.PathLike) -> None:
    """Rewrite a plot PNG with a 256-colour palette (about 2-3x smaller, same look).

    Line plots use few colours, so an adaptive palette without dithering keeps them
    visually identical; reports that embed many figures stay small.
    """
    from PIL import Image

    p = Path(path)
    with Image.open(p) as im:
        if im.mode == "P":
            return
        q = im.convert("RGB").quantize(
            colors=256, method=Image.Quantize.MEDIANCUT, dither=Image.Dither.NONE
        )
    tmp = p.with_name(p.name + ".tmp")
    q.save(tmp, format="PNG", optimize=True)
    os.replace(tmp, p)


@dataclass
class Report:
    """A document as blocks, rendered to Markdown and to self-contained HTML."""

    title: str
    blocks: list[tuple[str, Any]] = field(default_factory=list)

    def h(self, text: str, level: int = 2) -> None:
        self.blocks.append(("h", (level, text)))

    def p(self, text: str) -> None:
        self.blocks.append(("p", text))

    def ul(self, items: list[str]) -> None:
        self.blocks.append(("ul", list(items)))

    def table(self, header: list[str], rows: list[list[Any]]) -> None:
        self.blocks.append(("table", (header, rows)))

    def image(self, path: Path, caption: str) -> None:
        self.blocks.append(("img", (path, caption)))

    def markdown(self, base: Path) -> str:
        out = [f"# {self.title}\n"]
        for kind, val in self.blocks:
            if kind == "h":
                out.append(f"{'#' * val[0]} {val[1]}\n")
            elif kind == "p":
                out.append(val + "\n")
            elif kind == "ul":
                out.extend(f"- {item}" for item in val)
                out.append("")
            elif kind == "table":
                header, rows = val
                out.append("| " + " | ".join(header) + " |")
                out.append("|" + "---|" * len(header))
                for r in rows:
                    out.append("| " + " | ".join(str(c) for c in r) + " |")
                out.append("")
            elif kind == "img":
                path, caption = val
                out.append(f"![{caption}]({os.path.relpath(path, base)})\n")
                out.append(f"*{caption}*\n")
        return "\n".join(out)

    def html(self, *, embed: bool = True, base: Path | None = None) -> str:
        """The document as HTML: images inline (``embed``, one self-contained file) or as
        links relative to ``base`` (the folder the HTML is written into)."""
        body = [f"<h1>{html.escape(self.title)}</h1>"]
        for kind, val in self.blocks:
            if kind == "h":
                body.append(f"<h{val[0]}>{html.escape(val[1])}</h{val[0]}>")
            elif kind == "p":
                body.append(f"<p>{inline_markdown(val)}</p>")
            elif kind == "ul":
                body.append(
                    "<ul>" + "".join(f"<li>{inline_markdown(i)}</li>" for i in val) + "</ul>"
                )
            elif kind == "table":
                header, rows = val
                th = "".join(f"<th>{html.escape(str(c))}</th>" for c in header)
                trs = "".join(
                    "<tr>" + "".join(f"<td>{html.escape(str(c))}</td>" for c in r) + "</tr>"
                    for r in rows
                )
                body.append(
                    f'<div class="wide"><table><thead><tr>{th}</tr></thead>'
                    f"<tbody>{trs}</tbody></table></div>"
                )
            elif kind == "img":
                path, caption = val
                if embed:
                    data = base64.b64encode(Path(path).read_bytes()).decode("ascii")
                    src = f"data:image/png;base64,{data}"
                else:
                    src = html.escape(Path(os.path.relpath(path, base or ".")).as_posix())
                body.append(
                    f'<figure><img alt="{html.escape(caption)}" '
                    f'src="{src}"><figcaption>'
                    f"{html.escape(caption)}</figcaption></figure>"
                )
        style = (
            "body{font-family:system-ui,sans-serif;max-width:1100px;margin:2em auto;"
            "padding:0 1em;line-height:1.45;color:#222}table{border-collapse:collapse;"
            "margin:1em 0;font-size:0.9em}td,th{border:1px solid #ccc;padding:3px 7px;"
            "text-align:right;white-space:nowrap}th{background:#f3f3f3}"
            "td:first-child{text-align:left}.wide{overflow-x:auto}"
            "img{max-width:100%}figcaption{font-size:0.9em;color:#555}code{background:#f4f4f4}"
        )
        return (
            "<!DOCTYPE html><html><head><meta charset='utf-8'>"
            f"<title>{html.escape(self.title)}</title><style>{style}</style></head>"
            f"<body>{''.join(body)}</body></html>\n"
        )


def inline_markdown(text: str) -> str:
    """Minimal Markdown inline rendering for paragraphs: `code` and **bold**."""
    t = html.escape(text)
    t = re.sub(r"`([^`]+)`", r"<code>\1</code>", t)
    t = re.sub(r"\*\*([^*]+)\*\*", r"<b>\1</b>", t)
    t = re.sub(r"\[([^\]]+)\]\(([^)\s]+)\)", r'<a href="\2">\1</a>', t)
    return t
