"""frictionlib.book.alt_text: a captioned figure's image gets its caption as alt text (math as plain text)."""
from __future__ import annotations

import pytest
from docutils import nodes
from docutils.frontend import get_default_settings
from docutils.parsers.rst import Parser
from docutils.utils import new_document

from frictionlib.book import alt_text


def _figure(uri: str, alt: str | None, *caption_parts) -> tuple[nodes.document, nodes.image]:
    document = new_document("test", get_default_settings(Parser))
    image = nodes.image(uri=uri, **({"alt": alt} if alt is not None else {}))
    caption = nodes.caption("", "", *caption_parts)
    document += nodes.figure("", image, caption)
    return document, image


def _run(document) -> None:
    transform = alt_text.CaptionAltText.__new__(alt_text.CaptionAltText)
    transform.document = document
    transform.run()


@pytest.mark.parametrize("tex, text", [
    (r"\pm\Phi/\lambda", "±Φ/λ"), (r"-K\,\mathrm{sat}(s/\Phi)", "-K sat(s/Φ)"), ("v_1", "v1"),
    (r"v_1 = \kappa f\sqrt{A}", "v1 = κ f√A"), (r"|f - \hat f|", "|f - f̂|"), (r"|s| \le \Phi", "|s| ≤ Φ"),
    (r"\Phi = \delta_s", "Φ = δs"), ("K_{d}", "Kd")])
def test_tex_reads_as_plain_text(tex, text):
    assert alt_text.tex_to_text(tex) == text


def test_a_hashed_image_gets_its_caption_with_math_as_text():
    uri = "../_images/e492fb633ac3a275c0881125c15272900fe881b85399f84dfc8cf1f437a30b55.png"
    bound = r"\pm\Phi/\lambda"
    document, image = _figure(uri, uri, nodes.Text("Dotted: the bound "), nodes.math(bound, bound), nodes.Text("."))
    assert alt_text.needs_alt(image)
    _run(document)
    assert image["alt"] == "Dotted: the bound ±Φ/λ."
    assert not alt_text.needs_alt(image)


def test_an_image_without_alt_gets_it_and_one_with_its_own_keeps_it():
    document, image = _figure("x.png", None, nodes.Text("The width sweep."))
    _run(document)
    assert image["alt"] == "The width sweep."
    document, image = _figure("x.png", "A hand-written description", nodes.Text("The width sweep."))
    _run(document)
    assert image["alt"] == "A hand-written description"


def test_tex_to_text_refuses_what_is_not_text():
    with pytest.raises(TypeError, match="tex"):
        alt_text.tex_to_text(None)
