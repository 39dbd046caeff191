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
        category="sign",
        notebook="03_adaptive_control",
        kind="erratum",
        verdict="A sign error: the middle expression differs from the derivative by 2 a_m x_m.",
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
        category="sign",
        notebook="03_adaptive_control",
        kind="erratum",
        verdict="x_m' = -a_m x_m has its pole at -a_m; a pole at +a_m > 0 would be unstable.",
    ),
    Erratum(
        id="3.2.4-claim",
        section="3.2.4",
        location="conclusion of the MRAC Lyapunov argument",
        notes_say=r"$\dot V = -a_m e_1^2 \le 0$, 'hence this Lyapunov function establishes "
        "that the proposed MRAC stabilises the unknown plant'",
        correction=r"Stability is what $\dot V \le 0$ gives: $e_1$ and $\tilde k$ (so $k$ and $x$) "
        r"stay bounded. More follows: $e_1 \in L_2$ and $\dot e_1$ is bounded, so Barbalat's "
        r"lemma gives $e_1 \to 0$. Parameter convergence $k \to k^*$ does not follow; it "
        r"needs a persistently exciting reference.",
        why=r"$\dot V$ vanishes on the whole line $e_1 = 0$ for every $\tilde k$, so the "
        r"Lyapunov argument cannot say where $\tilde k$ ends; with a non-exciting reference "
        r"$k(t)$ settles at a value other than $k^*$ while $e_1 \to 0$.",
        category="further",
        notebook="03_adaptive_control",
        kind="beyond",
        verdict="The notes claim stability, which V' = -a_m e_1^2 <= 0 does prove; the row adds "
        "e_1 -> 0 (Barbalat) and that k need not reach k*.",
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
        category="index",
        notebook="03_adaptive_control",
        kind="erratum",
        verdict="theta_2* = a_1 - 1 does not match the model's y coefficient; a_2 - 1 does.",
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
        category="typo",
        notebook="03_adaptive_control",
        kind="erratum",
        verdict="Both printed laws update theta_1; theta_2 is never adapted.",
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
        category="claim",
        notebook="03_adaptive_control",
        kind="erratum",
        verdict="a_1, a_2 are polynomial coefficients, not poles, and the state of a second-order"
        " plant is (y, y').",
    ),
    Erratum(
        id="3.3.1-perfect-tracking",
        section="3.3.1",
        location="perfect-knowledge controller",
        notes_say=r"$u = \theta_1^*\dot y + \theta_2^* y + r$ 'will achieve perfect tracking'",
        correction=r"the closed loop has exactly the model's dynamics, so the error obeys "
        r"$\ddot e_1 + 2\dot e_1 + e_1 = 0$ and "
        r"$e_1(t) = (e_1(0) + (\dot e_1(0) + e_1(0))\,t)\,e^{-t}$: tracking is exact "
        r"($e_1 \equiv 0$) from matched initial states and asymptotic otherwise",
        why="Model matching fixes the dynamics of the loop; what is left of a mismatch in the "
        "initial state is the free response of the model, which decays.",
        category="further",
        notebook="03_adaptive_control",
        kind="beyond",
        verdict="The controller does match the closed loop to the model exactly (perfect model "
        "following); the row adds how the initial mismatch decays.",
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
        category="sign",
        notebook="03_adaptive_control",
        kind="erratum",
        verdict="Dividing the plant by s^2+2s+1 gives y (not y'') and +u/(s^2+2s+1) (not minus).",
    ),
    Erratum(
        id="3.3.2-least-squares",
        section="3.3.2",
        location="the example's adaptation law",
        notes_say=r"'a small example ... using least squares methods': "
        r"$\dot\theta_i = -\gamma_i\,\partial J/\partial\theta_i = \gamma_i\epsilon_1\phi_i$ "
        r"with $J = \epsilon_1^2/2$ and fixed gains $\gamma_i > 0$",
        correction=r"the law derived is the **gradient** method (steepest descent on the "
        r"instantaneous $\epsilon_1^2/2$). Least squares minimises the accumulated error "
        r"$\int_0^t \epsilon_1(\tau)^2\,d\tau$ and needs the covariance update: "
        r"$\dot\theta = P\phi\,\epsilon_1$, $\dot P = -P\phi\phi'P$ with "
        r"$\phi = (\dot y_f, y_f)$.",
        why=r"For the regression $y = \theta^{*\prime}\phi$ with $\phi = (\sin t, 1)$ the "
        r"least-squares law reproduces the batch minimiser of the accumulated error at every "
        r"time; the gradient law, whatever its gain, follows a different path.",
        category="claim",
        notebook="03_adaptive_control",
        kind="erratum",
        verdict="A fixed-gain gradient law is not least squares: it does not minimise the "
        "accumulated squared error.",
    ),
]
