"""Errata of notes section 3 (adaptive control)."""

from nlctrl_helpers.errata import Erratum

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
        id="3.2.4-pole",
        section="3.2.4",
        location="reference model and ideal gain",
        notes_say=r"$a_m$ 'is selected to be the desired pole location'; $u=-k^*x$ gives "
        r"'the model reference behaviour (i.e. pole at $a_m$)'",
        correction=r"the pole of $\dot x_m = -a_m x_m$ (and of the ideal closed loop "
        r"$\dot x = -a_m x$) is at $s = -a_m$; $a_m > 0$ is the desired *decay rate*",
        why=r"The characteristic polynomial of $\dot x = -a_m x$ is $s + a_m$, with root $-a_m$; "
        r"a pole at $+a_m > 0$ would be unstable.",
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
        r"It proves that $e_1$ and $\tilde k$ (so $k$ and $x$) stay bounded and, with Barbalat's "
        r"lemma ($e_1 \in L_2$ and $\dot e_1$ bounded), that $e_1 \to 0$; it does **not** prove "
        r"$k \to k^*$, which needs a persistently exciting signal.",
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
        why=r"Each parameter gets its own gradient step ($\partial J/\partial\theta_2 = "
        r"e_1\,\partial y/\partial\theta_2 \ne 0$); as printed, $\theta_2$ is never adapted and "
        "a constant reference leaves a steady tracking error.",
        kind="typo",
        notebook="03_adaptive_control",
    ),
    Erratum(
        id="3.3.1-poles",
        section="3.3.1",
        location="the unknown plant",
        notes_say=r"'$y \in R$ is the state, $a_i \in R$ is the unknown pole location'",
        correction=r"the state is $(y, \dot y) \in R^2$; $a_1, a_2$ are the coefficients of the "
        r"characteristic polynomial $s^2 + a_1 s + a_2$, whose roots "
        r"$(-a_1 \pm \sqrt{a_1^2 - 4a_2})/2$ are the poles",
        why=r"For $\ddot y = -a_1\dot y - a_2 y + u$ the transfer function is "
        r"$1/(s^2 + a_1 s + a_2)$; e.g. $a_1 = 3, a_2 = 2$ gives poles $-1, -2$, not $3$ or $2$.",
        kind="claim",
        notebook="03_adaptive_control",
    ),
    Erratum(
        id="3.3.1-perfect-tracking",
        section="3.3.1",
        location="perfect-knowledge controller",
        notes_say=r"$u = \theta_1^*\dot y + \theta_2^* y + r$ 'will achieve perfect tracking'",
        correction=r"it makes the error obey $\ddot e_1 + 2\dot e_1 + e_1 = 0$, so "
        r"$e_1(t) = (e_1(0) + (\dot e_1(0) + e_1(0))\,t)\,e^{-t} \to 0$: asymptotic tracking; "
        r"exact ($e_1 \equiv 0$) only when plant and model start from the same state",
        why="The controller matches the closed loop to the model's dynamics, not to the "
        "model's initial condition.",
        kind="claim",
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
        r"output $y$ (not $\ddot y$) and a **plus** sign on the filtered input. In the time "
        r"domain the identity holds up to initial-condition terms that decay like $t e^{-t}$.",
        kind="sign",
        notebook="03_adaptive_control",
    ),
]
