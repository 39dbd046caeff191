"""Errata of notes sections 4.6.1-4.6.2 (backstepping)."""

from . import Erratum

_NB = "05_backstepping"

ERRATA = [
    Erratum(
        id="4.6.1-closed-loop",
        section="4.6.1",
        location="virtual controller",
        notes_say=r"'we obtain in closed loop $\phi(\xi) = -k_1\xi$'",
        correction=r"with $\eta = \phi(\xi)$ the closed loop is $\dot\xi = -k_1\xi$ "
        r"($\phi$ itself is $-\xi^4 - \sin\xi - k_1\xi$)",
        why=r"Substituting $\eta = \phi(\xi)$ into (4.29) cancels $\xi^4 + \sin\xi$ and leaves "
        r"$\dot\xi = -k_1\xi$.",
        kind="typo",
        notebook=_NB,
    ),
    Erratum(
        id="4.6.1-v1dot",
        section="4.6.1",
        location="derivative of the first Lyapunov function",
        notes_say=r"$\dot V_1(\xi) = \xi\dot\xi = -k_2\xi^2$",
        correction=r"$\dot V_1(\xi) = \xi\dot\xi = -k_1\xi^2$",
        why=r"Only $k_1$ appears in the virtual loop $\dot\xi = -k_1\xi$; $k_2$ is introduced "
        "later, in the second step.",
        kind="index",
        notebook=_NB,
    ),
    Erratum(
        id="4.6.1-nu",
        section="4.6.1",
        location="control law (4.33)",
        notes_say=r"$\nu = -\xi - (4\xi^3 + \cos\xi + k_1)(z - k_1\xi) - k_2\nu$",
        correction=r"$\nu = -\xi - (4\xi^3 + \cos\xi + k_1)(z - k_1\xi) - k_2 z$",
        why=r"The law must make the bracket in $\dot V$ equal $-k_2 z$, giving "
        r"$\dot V = -k_1\xi^2 - k_2 z^2$; as printed, $\nu$ appears on both sides.",
        kind="typo",
        notebook=_NB,
    ),
    Erratum(
        id="4.6.2-phidot-sign",
        section="4.6.2",
        location="general backstepping design",
        notes_say=r"$\dot V = -k_1\xi^2 + z(\xi + \dot\phi(\xi) + \nu)$ and "
        r"$\nu = -\xi - \dot\phi(\xi) - k_2 z$",
        correction=r"$\dot z = \nu - \dot\phi$, so $\dot V = -k_1\xi^2 + z(\xi - \dot\phi + \nu)$ "
        r"and $\nu = -\xi + \dot\phi - k_2 z$, with "
        r"$\dot\phi = \phi'(\xi)\,(f(\xi) + \eta)$",
        why=r"$z = \eta - \phi(\xi)$ differentiates to $\dot z = \dot\eta - \dot\phi$. The "
        r"4.6.1 example has the sign right: there $-\dot\phi = (4\xi^3+\cos\xi+k_1)\dot\xi$.",
        kind="sign",
        notebook=_NB,
    ),
]
