"""Comparative words decided on intervals (frictionlib.book.wording)."""
import pytest

from frictionlib.book import wording
from frictionlib.verdicts import Estimate


def test_relation_word_follows_the_intervals_not_the_points():
    words = dict(above="larger than", below="smaller than", within="within the noise of")
    assert wording.relation_word((1.2, 1.1, 1.3), (1.0, 0.95, 1.05), **words) == "larger than"
    assert wording.relation_word((1.0, 0.95, 1.05), (1.2, 1.1, 1.3), **words) == "smaller than"
    # 1.02 against 0.99 with overlapping intervals: the chapter-5 misreading, now "within the noise"
    assert wording.relation_word((1.02, 0.995, 1.044), (0.988, 0.921, 1.054), **words) == "within the noise of"
    assert wording.relation_word(Estimate(2.0, 1.9, 2.1), 1.0, "beats", "loses to") == "beats"
    assert wording.relation_word(1.0, 1.0, "a", "b") == "within the noise"


@pytest.mark.parametrize("bad", [(1.0, 1.1, 1.2), (1.0, 0.9), float("nan")])
def test_relation_word_refuses_a_malformed_estimate(bad):
    with pytest.raises(ValueError):
        wording.relation_word(bad, 1.0, "a", "b")


def test_relation_word_needs_words():
    with pytest.raises(ValueError, match="word"):
        wording.relation_word(1.0, 2.0, "", "b")


def test_levels_text_groups_consecutive_levels():
    rel = ["within the noise", "within the noise", "below", "below", "within the noise", "above", "above"]
    text = wording.levels_text([1, 2, 4, 8, 16, 32, 64], rel, {"within the noise": "within the noise of it"})
    assert text == ("within the noise of it at 1 and 2 times, below at 4 and 8 times, "
                    "within the noise of it at 16 times and above from 32 times")
    assert wording.levels_text([1.5], ["above"]) == "above at 1.5 times"
    with pytest.raises(ValueError, match="same length"):
        wording.levels_text([1, 2], ["above"])
    with pytest.raises(ValueError, match="among"):
        wording.levels_text([1], ["overtakes"])
