"""Errata of notes section 3 (adaptive control)."""

from . import Erratum

ERRATA = [
    Erratum(
        id="3.2.4-e1dot",
        section="3.2.4",
        location="MRAC error dynamics",
        notes_say=r"$\dot e_1 = (a-k)x - a_m x_m = -a_m e_1 - \tilde k x$",
        correction=r"$\dot e_1 = (a-k)x + a_m x_m = -a_m e_1 - \tilde k x$",
        why=r"$\dot x_m = -a_m x_m$, so $-\dot x_m = +a_m x_m$; only with the plus sign does the "
        r"middle expression equal the (correct) right-hand side $-a_m e_1 - \tilde k x$.",
        kind="sign",
        notebook="03_adaptive_control",
    ),
    Erratum(
        id="3.2.4-claim",
        section="3.2.4",
        location="conclusion of the MRAC Lyapunov argument",
        notes_say=r"$\dot V = -a_m e_1^2 \le 0$, 'hence this Lyapunov function establishes "
        "that the proposed MRAC stabilises the unknown plant'",
        correction=r"$\dot V = -a_m e_1^2$ is only negative *semi*-definite in $(e_1, \tilde k)$. "
        r"It proves that $e_1$ and $\tilde k$ stay bounded and (with Barbalat's lemma, since "
        r"$\ddot V$ is bounded) that $e_1 \to 0$; it does **not** prove $k \to k^*$, which needs "
        "a persistently exciting signal.",
        why=r"$\dot V$ vanishes on the whole line $e_1 = 0$ for any $\tilde k$; simulations show "
        r"$k(t)$ settling at a value other than $k^*$ when the reference is not exciting.",
        kind="claim",
        notebook="03_adaptive_control",
    ),
    Erratum(
        id="3.3.1-theta2",
        section="3.3.1",
        location="perfect-knowledge controller",
        notes_say=r"$\theta_2^* = a_1 - 1$",
        correction=r"$\theta_2^* = a_2 - 1$",
        why=r"With $u = \theta_1\dot y + \theta_2 y + r$ the closed loop is "
        r"$\ddot y = -(a_1-\theta_1)\dot y - (a_2-\theta_2) y + r$; matching the model "
        r"$\ddot y_m = -2\dot y_m - y_m + r$ needs $a_1-\theta_1 = 2$ and $a_2 - \theta_2 = 1$.",
        kind="index",
        notebook="03_adaptive_control",
    ),
    Erratum(
        id="3.3.1-mit-label",
        section="3.3.1",
        location="MIT rule",
        notes_say=r"$\dot\theta_1 = -\gamma_1 e_1 \partial y/\partial\theta_1,\ "
        r"\dot\theta_1 = -\gamma_2 e_1 \partial y/\partial\theta_2$",
        correction=r"the second law updates $\theta_2$: "
        r"$\dot\theta_2 = -\gamma_2 e_1 \partial y/\partial\theta_2$",
        why="Each parameter gets its own gradient step; as printed, theta_2 is never adapted.",
        kind="typo",
        notebook="03_adaptive_control",
    ),
    Erratum(
        id="3.3.2-filtered",
        section="3.3.2",
        location="filtered plant parametrisation",
        notes_say=r"$\ddot y = \theta_1^*\dot y_f + \theta_2^* y_f + u_f$ with "
        r"$u_f = -\frac{1}{s^2+2s+1}u$",
        correction=r"$y = \theta_1^*\dot y_f + \theta_2^* y_f + u_f$ with "
        r"$\dot y_f = -\frac{1}{s^2+2s+1}\dot y$, $y_f = -\frac{1}{s^2+2s+1}y$ and "
        r"$u_f = +\frac{1}{s^2+2s+1}u$",
        why=r"Adding $2\dot y + y$ to both sides of the plant gives "
        r"$(s^2+2s+1)y = -\theta_1^* s y - \theta_2^* y + u$; dividing by $s^2+2s+1$ gives the "
        r"output $y$ (not $\ddot y$) and a **plus** sign on the filtered input.",
        kind="sign",
        notebook="03_adaptive_control",
    ),
]
