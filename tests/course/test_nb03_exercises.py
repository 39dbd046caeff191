"""The notebook-03 checks accept right answers, reject wrong ones, never reveal the answer."""

import pytest
import sympy as sp

from nlctrl_helpers.course.nb03_adaptive import exercises as nb03
from nlctrl_helpers.course.nb03_adaptive.exercises import a1, a2, e, gamma, r, s

CASES = [
    ("check_ideal_parameters", [a1 - 2, a2 - 1], [a1 - 2, a1 - 1]),
    ("check_ldot", -gamma * e * r, gamma * e * r),
    (
        "check_lyapunov_conclusion",
        "e1 -> 0 and k stays bounded, but k need not converge to k*",
        "k -> k* from every initial condition",
    ),
    ("check_threshold_scaling", 2.0, 4.0),
    ("check_schedule_gain", 0.2, 0.45),
    ("check_filtered_input", 1 / (s**2 + 2 * s + 1), -1 / (s + 1) ** 2),
]


@pytest.mark.parametrize(("name", "right", "wrong"), CASES, ids=[c[0] for c in CASES])
def test_right_wrong_and_unanswered(name, right, wrong):
    check = getattr(nb03, name)
    assert check(right).passed
    result = check(wrong)
    assert not result.passed and result.answered and result.hint
    pending = check(...)
    assert not pending.passed and not pending.answered


@pytest.mark.parametrize(("name", "right", "wrong"), CASES, ids=[c[0] for c in CASES])
def test_messages_do_not_contain_the_answer(name, right, wrong):
    check = getattr(nb03, name)
    text = str(check(wrong)) + repr(check)
    if isinstance(right, str):
        assert right not in str(check(wrong))
    elif isinstance(right, list):
        assert all(str(v) not in text for v in right)
    else:
        assert (
            str(sp.sympify(right)) not in text
            and repr(float(right) if not isinstance(right, sp.Basic) else right) not in text
        )


def test_equivalent_forms_are_accepted():
    assert nb03.check_ldot(-(e * r) * gamma).passed
    assert nb03.check_schedule_gain(1 / 5).passed
    assert nb03.check_lyapunov_conclusion("b").passed


@pytest.mark.parametrize(
    ("wrong", "hint"),
    [
        (0.7, "sign"),
        (-0.2, "sign"),
        (0.45, "left out m_alpha"),
        (0.4, "m_delta"),
        (-0.24955, "kPa"),
    ],
)
def test_schedule_gain_hints_name_the_likely_mistake(wrong, hint):
    # 0.7 is the sign error on m_alpha: the hint must say so, not just "too large"
    result = nb03.check_schedule_gain(wrong)
    assert not result.passed and hint in result.hint and "too large" not in result.hint
