"""Errata of notes section 4.6.3 (wheeled robot)."""

from nlctrl_helpers.errata import Erratum

_NB = "06_wheeled_robot"

ERRATA = [
    Erratum(
        id="4.6.3-atan2",
        section="4.6.3",
        location="polar coordinates",
        notes_say=r"$z_2 = \tan^{-1}(y^c/x^c)$",
        correction=r"$z_2 = \operatorname{atan2}(y^c, x^c)$, the four-quadrant angle",
        why=r"$\tan^{-1}(y/x)$ only covers $(-\pi/2, \pi/2)$ and is undefined at $x^c = 0$: a "
        r"robot with $x^c<0$ would get the angle of the opposite point, and $\dot z_1 = "
        r"u_1\cos z_3$, $\dot z_2 = -u_1\sin z_3/z_1$ would both change sign there.",
        category="typo",
        notebook=_NB,
        kind="erratum",
        verdict="arctan(y/x) gives the opposite angle for x < 0, and the printed polar rates then"
        " have the wrong sign.",
    ),
    Erratum(
        id="4.6.3-claim",
        section="4.6.3",
        location="conclusion",
        notes_say=r"$\dot V = -(z_1\cos z_3)^2 - z_3^2$ 'and hence the controller system is "
        "stable'",
        correction=r"stable, yes; and the robot also reaches the goal, by LaSalle's invariance "
        r"principle: $\dot V$ vanishes on the whole line $z_1 = z_3 = 0$ (any $z_2$), and "
        r"there $\dot z_3 = -z_2$, so $z_3$ stays 0 only if $z_2 = 0$: the largest invariant "
        r"set in $\{\dot V = 0\}$ is the origin.",
        why=r"With $u_1 = -z_1\cos z_3$ substituted, the $z_1$ in $\dot z_2$ cancels and the "
        r"closed-loop polar model is smooth on all of $\mathbb{R}^3$ (also at $z_1 = 0$), "
        r"autonomous, and $V$ is radially unbounded, so LaSalle gives global convergence of "
        r"$z$, hence of the pose $x^c = z_1\cos z_2$, $y^c = z_1\sin z_2$, "
        r"$\theta = z_2 - z_3$. Theorem 4.3 alone would need $\dot V$ negative definite, "
        r"which it is not.",
        category="further",
        notebook=_NB,
        kind="beyond",
        verdict="The notes claim stability, which V' <= 0 does prove; the row adds convergence by"
        " LaSalle.",
    ),
]
