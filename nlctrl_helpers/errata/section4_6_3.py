"""Errata of notes section 4.6.3 (wheeled robot)."""

from . import Erratum

_NB = "06_wheeled_robot"

ERRATA = [
    Erratum(
        id="4.6.3-atan2",
        section="4.6.3",
        location="polar coordinates",
        notes_say=r"$z_2 = \tan^{-1}(y^c/x^c)$",
        correction=r"$z_2 = \operatorname{atan2}(y^c, x^c)$, the four-quadrant angle",
        why=r"$\tan^{-1}(y/x)$ only covers $(-\pi/2, \pi/2)$: a robot with $x^c<0$ would get "
        r"the angle of the opposite point, and the derivation of $\dot z_1 = u_1\cos z_3$ fails.",
        kind="typo",
        notebook=_NB,
    ),
    Erratum(
        id="4.6.3-claim",
        section="4.6.3",
        location="conclusion",
        notes_say=r"$\dot V = -(z_1\cos z_3)^2 - z_3^2$ 'and hence the controlled system is "
        "stable'",
        correction=r"$\dot V$ is only negative **semi**-definite (it vanishes for $z_3 = 0$, "
        r"$z_1\cos z_3 = 0$ and any $z_2$). It gives stability and boundedness; convergence of "
        r"all of $z$ needs LaSalle's invariance principle: on $\{\dot V = 0\}$ we have "
        r"$z_1 = z_3 = 0$ and then $\dot z_3 = -z_2 \cdot 1 = -z_2$, so $z_3$ stays 0 only if "
        r"$z_2 = 0$.",
        why=r"With $u_1 = -z_1\cos z_3$ substituted, the $z_1$ in $\dot z_2$ cancels and the "
        r"closed-loop polar model is smooth, autonomous and $V$ is radially unbounded, so "
        r"LaSalle's principle gives global convergence of $z$; the sign of $\dot V$ alone does "
        "not.",
        kind="claim",
        notebook=_NB,
    ),
]
