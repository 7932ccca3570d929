"""Throttled: a lookup asked at most once per period."""

import time

import pytest

from quad_msgs_py.throttled import Throttled


def test_the_question_is_asked_once_per_period_and_its_new_answer_seen_after_it():
    answers, asked = [False, True], []

    def question():
        asked.append(time.monotonic())
        return answers[min(len(asked) - 1, 1)]

    check = Throttled(question, 0.05)
    assert [check.check() for _ in range(100)] == [False] * 100 and len(asked) == 1
    time.sleep(0.06)
    assert check.check() is True and len(asked) == 2
    assert Throttled(question, 0.0).check() is True and len(asked) == 3  # period 0: every call asks


def test_a_bad_period_is_refused():
    with pytest.raises(ValueError, match="period_s"):
        Throttled(lambda: True, -1.0)
