"""Errata of notes sections 4.1-4.5 (Lyapunov stability)."""

from . import Erratum

_NB = "04_lyapunov_stability"

ERRATA = [
    Erratum(
        id="4.3-thm42-strict",
        section="4.3",
        location="Theorem 4.2",
        notes_say=r"stability if $V$ is a $C^1$ lpdf with $\dot V(t,x) < 0$ for all $x \in B_r$",
        correction=r"stability needs only $\dot V(t,x) \le 0$ on $B_r$; asymptotic stability "
        r"follows when $-\dot V$ is an lpdf (negative definite: $\dot V<0$ for $x \ne 0$)",
        why=r"$\dot V(t,0) = 0$ at the equilibrium, so $\dot V < 0$ on all of $B_r$ can never "
        r"hold; the strict inequality belongs to $x \neq 0$ and to the asymptotic statement.",
        kind="claim",
        notebook=_NB,
    ),
    Erratum(
        id="4.4-lyap-eq",
        section="4.4",
        location="Theorem 4.4, condition 3",
        notes_say=r"$AP + A'P = -Q$",
        correction=r"$A'P + PA = -Q$",
        why=r"$\frac{d}{dt}(x'Px) = \dot x'Px + x'P\dot x = x'(A'P + PA)x$ for $\dot x = Ax$. "
        r"The printed form is not even symmetric in general, so it cannot equal $-Q$.",
        kind="typo",
        notebook=_NB,
    ),
    Erratum(
        id="4.4.1-proof-bound",
        section="4.4.1",
        location="proof of Theorem 4.5",
        notes_say=r"$\|f_1(x)\| \le \frac{2\rho}{\beta} x'x$, then $|2x'Pf_1(x)| \le "
        r"\frac{2\rho}{\beta}x'x$, then '$\dot V$ is a locally positive definite function' and "
        "'the conditions of Thm 4.3 are satisfied'",
        correction=r"choose $r$ with $\|f_1(x)\| \le \frac{\rho}{\beta}\|x\|$ on $B_r$ "
        r"($0<\rho<\tfrac12$, $\beta = \lambda_{\max}(P)$); then $|2x'Pf_1(x)| \le "
        r"2\beta\|x\|\,\|f_1(x)\| \le 2\rho\, x'x$ and $\dot V \le -(1-2\rho)x'x$: $\dot V$ is "
        r"locally **negative** definite, and the **local** result (Theorem 4.2, with quadratic "
        r"bounds for the exponential rate) applies, not the global Theorem 4.3.",
        why=r"The printed bound mixes $\|x\|^2$ with the $\|x\|$ needed by (4.15) and loses the "
        r"factor $\beta$ from $\|P\|$; and a decrease that holds only on $B_r$ cannot give a "
        "global conclusion.",
        kind="derivation",
        notebook=_NB,
    ),
    Erratum(
        id="4.5-def12-limit",
        section="4.5",
        location="Definition 12",
        notes_say=r"$\|x_k\| \to 0$ as $k \to 0$",
        correction=r"$\|x_k\| \to 0$ as $k \to \infty$",
        why="Attractivity is a statement about the limit of large times.",
        kind="typo",
        notebook=_NB,
    ),
    Erratum(
        id="4.5-thm47-norm",
        section="4.5",
        location="argument for Theorem 4.7",
        notes_say=r"$\|x_{k+1}\| = \|Ax_k\| \le \lambda_A\|x_k\|$ with $\lambda_A$ the spectral "
        r"radius of $A$, so $V = \|x_k\|$ decreases",
        correction=r"in general $\|Ax\| \le \|A\|\,\|x\|$ with the *induced* norm, and "
        r"$\|A\| \ge \lambda_A$; for a non-normal $A$ with $\lambda_A < 1$ the Euclidean norm can "
        r"grow for many steps. A valid Lyapunov function is $V = x'Px$ with $A'PA - P = -Q$ "
        r"(discrete Lyapunov equation), which exists exactly when $\lambda_A < 1$.",
        why=r"Counterexample: $A = \begin{pmatrix}0.5 & 4\\ 0 & 0.5\end{pmatrix}$ has "
        r"$\lambda_A = 0.5$ but $\|Ae_2\| = \|(4, 0.5)\| > 4 = 4\|e_2\|$.",
        kind="derivation",
        notebook=_NB,
    ),
]
