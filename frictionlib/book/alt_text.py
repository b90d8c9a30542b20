"""A Sphinx extension of the book: every figure's image gets its caption as alt text.

myst-nb renders a notebook figure (a cell with ``mystnb: figure: caption``) as
an image whose ``alt`` is its file name, a content hash, which is all a screen
reader or a reader without images gets. :class:`CaptionAltText` runs after
myst-nb has chosen each output's MIME type and copies the caption's text into
the ``alt`` of every image of a captioned figure that has no alt text of its
own; math in the caption is read as plain text (``$\\pm\\Phi/\\lambda$`` gives
``±Φ/λ``). Declared in ``_config.yml`` (``sphinx: extra_extensions``).
"""
from __future__ import annotations

import re
import unicodedata

from docutils import nodes

__all__ = ["tex_to_text", "caption_text", "needs_alt", "CaptionAltText", "setup"]

#: TeX commands that are not Greek letters, read as text
_COMMANDS = {"pm": "±", "mp": "∓", "le": "≤", "leq": "≤", "ge": "≥", "geq": "≥", "times": "×",
             "cdot": "·", "approx": "≈", "infty": "∞", "to": "→", "ll": "≪", "gg": "≫",
             "neq": "≠", "ne": "≠", "partial": "∂", "dot": "", "left": "", "right": ""}
#: spacing commands (``\,``, ``\;``, ``\!``, ``\ ``)
_SPACING = re.compile(r"\\[,;:! ]")
#: accents that put a combining mark on the next symbol: ``\hat f`` -> f̂
_ACCENTS = {"hat": "\u0302", "bar": "\u0304", "tilde": "\u0303", "dot": "\u0307"}


def _greek(name: str) -> str | None:
    spelled = {"lambda": "lamda", "Lambda": "lamda"}.get(name, name)
    case = "CAPITAL" if name[0].isupper() else "SMALL"
    try:
        return unicodedata.lookup(f"GREEK {case} LETTER {spelled.upper()}")
    except KeyError:
        return None


def tex_to_text(tex: str) -> str:
    """Inline TeX as plain text for alt text: Greek letters and common symbols as Unicode,
    ``\\mathrm{sat}`` as ``sat``, ``\\sqrt{A}`` as ``√A``, subscripts written on the line
    (``v_1`` as ``v1``), braces dropped."""
    if not isinstance(tex, str):
        raise TypeError(f"tex must be a string, got {type(tex).__name__}")
    text = _SPACING.sub(" ", tex)
    text = re.sub(r"\\(?:mathrm|text|mathit|mathbf|operatorname)\{([^{}]*)\}", r"\1", text)
    text = re.sub(r"\\sqrt\{([^{}]*)\}", lambda m: "√" + (m.group(1) if len(m.group(1)) == 1
                                                          else f"({m.group(1)})"), text)
    text = re.sub(r"\\(hat|bar|tilde|dot)\s*\{?([A-Za-z])\}?", lambda m: m.group(2) + _ACCENTS[m.group(1)],
                  text)

    def command(m: re.Match) -> str:
        name = m.group(1)
        if name in _COMMANDS:
            return _COMMANDS[name]
        return _greek(name) or name

    text = re.sub(r"\\([A-Za-z]+)", command, text)
    text = re.sub(r"[_^]\{([^{}]*)\}", r"\1", text)
    text = re.sub(r"[_^](\S)", r"\1", text)
    text = text.replace("{", "").replace("}", "").replace("\\", "")
    return re.sub(r"\s+", " ", text).strip()


def caption_text(caption: nodes.Node) -> str:
    """The text of a caption node as a reader hears it: math through :func:`tex_to_text`."""
    parts = []
    for node in caption.findall(lambda n: isinstance(n, (nodes.Text, nodes.math))):
        if isinstance(node, nodes.math):
            parts.append(tex_to_text(node.astext()))
        elif not any(isinstance(a, nodes.math) for a in _ancestors(node)):
            parts.append(node.astext())
    return re.sub(r"\s+", " ", "".join(parts)).strip()


def _ancestors(node: nodes.Node):
    parent = node.parent
    while parent is not None:
        yield parent
        parent = parent.parent


#: an alt text that is a file name or a content hash, not a description
_FILE_LIKE = re.compile(r"^(.*/)?[0-9a-f]{16,}(\.\w+)?$|\.(png|jpe?g|svg|gif)$", re.I)


def needs_alt(image: nodes.image) -> bool:
    """Whether an image lacks alt text of its own (none, empty, its file name or a hash)."""
    alt = (image.get("alt") or "").strip()
    return not alt or alt == image.get("uri") or bool(_FILE_LIKE.search(alt))


try:  # Sphinx is a dependency of the book extras only
    from sphinx.transforms.post_transforms import SphinxPostTransform
except ImportError:  # pragma: no cover - the library without the book extras
    SphinxPostTransform = object


class CaptionAltText(SphinxPostTransform):
    """Give each image of a captioned figure its caption's text as alt text."""

    #: after myst-nb's SelectMimeType (priority 4), which leaves the one image a figure shows
    default_priority = 500

    def run(self, **kwargs) -> None:
        for figure in self.document.findall(nodes.figure):
            captions = [c for c in figure.children if isinstance(c, nodes.caption)] or \
                list(figure.findall(nodes.caption))
            if not captions:
                continue
            text = caption_text(captions[0])
            if not text:
                continue
            for image in figure.findall(nodes.image):
                if needs_alt(image):
                    image["alt"] = text


def setup(app) -> dict:
    """Register :class:`CaptionAltText` (Sphinx calls this for ``extra_extensions``)."""
    app.add_post_transform(CaptionAltText)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
