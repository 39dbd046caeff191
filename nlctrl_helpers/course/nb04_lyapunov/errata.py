"""Errata of notes sections 4.1-4.5 (Lyapunov stability)."""

from nlctrl_helpers.errata import Erratum

_NB = "04_lyapunov_stability"

ERRATA = [
    Erratum(
        id="4.1-everywhere",
        section="4.1",
        location="second bullet of the intuitive explanation",
        notes_say="the function 'has everywhere a negative derivative with respect to time'",
        correction=r"$\dot V(0) = 0$ always; what is asked is $\dot V(x) < 0$ for every $x \neq 0$ "
        r"near the equilibrium (asymptotic stability), and already $\dot V \le 0$ there gives "
        r"stability (Theorem 4.2).",
        why=r"At the equilibrium $f(0) = 0$, so $\dot V(0) = \nabla V(0)\cdot f(0) = 0$ for every "
        r"$C^1$ candidate: 'negative everywhere' is impossible, and asking for it hides the "
        r"semidefinite case (the pendulum's energy).",
        kind="claim",
        notebook=_NB,
    ),
    Erratum(
        id="4.2.2-pnorm-inf",
        section="4.2.2",
        location="p-norm formula",
        notes_say=r"$\|x\|_p = (\sum_i |x^i|^p)^{1/p}$ for $p \in [1, \infty]$ (printed "
        r"as 1./p), "
        r"$x \in \mathbb{R}^N$",
        correction=r"the sum formula is for $p \in [1, \infty)$; "
        r"$\|x\|_\infty = \max_i |x^i|$, its "
        r"limit as $p \to \infty$; and $x \in \mathbb{R}^n$.",
        why=r"Taken literally at $p = \infty$ the formula is $(\infty)^0$ or $0^0$, not a number; "
        r"for $x = (3, -4, 1)$ the $p$-norms tend to $4 = \max_i|x^i|$.",
        kind="claim",
        notebook=_NB,
    ),
    Erratum(
        id="4.2.3-kl-s0",
        section="4.2.3",
        location=r"Definition 1 (class $\mathcal{KL}$)",
        notes_say=r"$\beta(s, \cdot)$ is of class $\mathcal{L}$ for each $s \ge 0$",
        correction=r"$\beta(s, \cdot)$ is of class $\mathcal{L}$ for each $s > 0$ "
        r"(and $\beta(\cdot, t)$ of class $\mathcal{K}$ for each $t \ge 0$).",
        why=r"$\beta(\cdot, t) \in \mathcal{K}$ forces $\beta(0, t) = 0$ for all $t$, a constant, "
        r"which is not strictly decreasing: with $s \ge 0$ no function is of class "
        r"$\mathcal{KL}$, not even $s e^{-t}$.",
        kind="claim",
        notebook=_NB,
    ),
    Erratum(
        id="4.2.4-def8-uniform",
        section="4.2.4",
        location="Definition 8",
        notes_say="(uniformly) asymptotically stable if it is (uniformly) stable and attractive",
        correction=r"uniformly asymptotically stable needs uniform stability **and uniform "
        r"attractivity**: one $\eta > 0$ for all $t_0$, and convergence uniform in $t_0$ "
        r"(for each $\epsilon$ a $T(\epsilon)$ with $\|s(t, t_0, x_0)\| < \epsilon$ for "
        r"$t \ge t_0 + T$).",
        why=r"$\dot x = -x/(1+t)$ has $s(t, t_0, x_0) = x_0 (1 + t_0)/(1 + t)$: uniformly stable "
        r"($|s| \le |x_0|$) and attractive, but halving takes $1 + t_0$ seconds, unbounded in "
        r"$t_0$, so it is not uniformly asymptotically stable.",
        kind="claim",
        notebook=_NB,
    ),
    Erratum(
        id="4.2.4-def9-t0",
        section="4.2.4",
        location="Definitions 9 and 10",
        notes_say=r"$\|s(t, t_0, x_0)\| \le a\|x_0\| \exp(-bt)$ for all $t \ge t_0$ (and in "
        r"Definition 10 'constants $r$, a, b' for a bound on all of $\mathbb{R}^n$)",
        correction=r"$\|s(t, t_0, x_0)\| \le a\|x_0\| \exp(-b(t - t_0))$ "
        r"for all $t \ge t_0 \ge 0$; "
        r"Definition 10 needs only $a, b > 0$.",
        why=r"At $t = t_0$ the printed bound asks $1 \le a e^{-b t_0}$, false once "
        r"$t_0 > \ln(a)/b$: even $\dot x = -x$ would not be exponentially stable. The decay "
        r"is measured from the initial time.",
        kind="typo",
        notebook=_NB,
    ),
    Erratum(
        id="4.2.4-hierarchy",
        section="4.2.4",
        location="sentence after Definition 9",
        notes_say="asymptotically stable is stronger than 'stable and attractive'",
        correction="asymptotically stable *is* stable and attractive (Definition 8). The chain is: "
        "exponentially stable implies asymptotically stable, which is strictly stronger than "
        "stable alone and than attractive alone (attractive does not imply stable).",
        why=r"Separating examples: $\dot x_1 = x_2, \dot x_2 = -x_1$ is stable, not attractive; "
        r"Vinograd's system is attractive, not stable; $\dot x = -x^3$ is asymptotically, not "
        r"exponentially stable.",
        kind="claim",
        notebook=_NB,
    ),
    Erratum(
        id="4.2.4-thm41-t0",
        section="4.2.4",
        location="Theorem 4.1",
        notes_say=r"stable iff 'for each $t \ge t_0$' there exist $r(t_0)$ and "
        r"$\phi_{t_0} \in \mathcal{K}$ with $\|s(t, t_0, x_0)\| \le \phi_{t_0}(\|x_0\|)$",
        correction=r"stable iff **for each $t_0 \ge 0$** there exist $r(t_0) > 0$ and "
        r"$\phi_{t_0} \in \mathcal{K}$ with $\|s(t, t_0, x_0)\| \le \phi_{t_0}(\|x_0\|)$ for all "
        r"$t \ge t_0$ and $x_0 \in B_{r(t_0)}$ "
        r"(uniformly stable: one $r$ and $\phi$ for all $t_0$).",
        why=r"If $\phi$ could change with $t$, the unstable $\dot x = x$ would qualify "
        r"($\phi_t(s) = e^{t - t_0} s$); one $\phi$ per $t_0$ must hold for all $t \ge t_0$.",
        kind="index",
        notebook=_NB,
    ),
    Erratum(
        id="4.3-thm42-strict",
        section="4.3",
        location="Theorem 4.2",
        notes_say=r"stability if $V$ is a $C^1$ lpdf with $\dot V(t,x) < 0$ "
        r"for $t \ge t_0$ and all $x_0 \in B_r$",
        correction=r"stability needs only $\dot V(t,x) \le 0$ for all $t \ge 0$ and all "
        r"$x \in B_r$ (the state, not the initial state $x_0$); asymptotic stability follows when "
        r"$-\dot V$ is an lpdf (negative definite: $\dot V<0$ for $x \ne 0$), see also "
        r"4.3-thm43-decrescent for time-varying $V$.",
        why=r"$\dot V(t,0) = 0$ at the equilibrium, so $\dot V < 0$ on all of $B_r$ can never "
        r"hold; the strict inequality belongs to $x \neq 0$ and to the asymptotic statement.",
        kind="claim",
        notebook=_NB,
    ),
    Erratum(
        id="4.3-thm43-decrescent",
        section="4.3",
        location=r"Theorem 4.3 (and the asymptotic part of Theorem 4.2) for time-varying $V$",
        notes_say=r"globally asymptotically stable if $V(t, x)$ is a $C^1$ pdf, "
        r"$\dot V$ is ndf and $V(x) \to \infty$ as $\|x\| \to \infty$",
        correction=r"for $V(t, x)$ one also needs $V$ **decrescent**: "
        r"$\alpha_1(\|x\|) \le V(t,x) \le \alpha_2(\|x\|)$ with $\alpha_1, \alpha_2 \in "
        r"\mathcal{K}_\infty$, and $\dot V(t,x) = \partial_t V + \nabla_x V\, f \le "
        r"-\alpha_3(\|x\|)$; then the origin is globally *uniformly* asymptotically stable "
        r"(Khalil, Thm 4.9). For time-invariant $V(x)$ the printed statement is right.",
        why=r"Massera's counterexample: $\dot x = (g'(t)/g(t))\,x$ with $g > 0$ having peaks "
        r"$g(n) = 1$ and $\int_0^\infty g^2 < c$; $V = (x^2/g^2)(c - \int_0^t g^2)$ is positive "
        r"definite, radially unbounded, $\dot V = -x^2$, yet $x(n) = x_0 g(n)/g(0)$ never tends "
        r"to 0.",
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
        id="4.4.1-setup",
        section="4.4.1",
        location="set-up of the linearisation and Theorem 4.5",
        notes_say=r"'consider a time-variance system and suppose $f(0) - 0$', "
        r"$A = \frac{\partial f}{\partial x}$, 'we assume $f$ is continuous ... in the sense "
        r"(4.15)', and Theorem 4.5 for '$f$ time-variant'",
        correction=r"a **time-invariant** $f(x)$ with $f(0) = 0$, $A = \frac{\partial f}{\partial "
        r"x}\big|_{x=0}$; (4.15) says that $f$ is *differentiable* at 0 with derivative $A$ "
        r"(automatic for $C^1$ $f$), which is more than continuity.",
        why=r"$f(x) = |x|$ is continuous with $f(0) = 0$ but no $A$ satisfies (4.15). And for "
        r"time-varying systems frozen-time eigenvalues prove nothing: the Markus-Yamabe matrix "
        r"$A(t)$ has eigenvalues $-\tfrac14 \pm \tfrac{\sqrt 7}{4} i$ for every $t$, yet "
        r"$x(t) = e^{t/2}(\cos t, -\sin t)$ solves $\dot x = A(t)x$.",
        kind="typo",
        notebook=_NB,
    ),
    Erratum(
        id="4.4.1-proof-bound",
        section="4.4.1",
        location="proof of Theorem 4.5",
        notes_say=r"$\|f_1(x)\| \le \frac{2\rho}{\beta} x'x$, then $|2x'Pf_1(x)| \le "
        r"\frac{2\rho}{\beta}x'x$, then $\dot V < -(1-2\rho)x'x$, '$\dot V$ is a locally positive "
        "definite function' and 'the conditions of Thm 4.3 are satisfied'",
        correction=r"choose $r$ with $\|f_1(x)\| \le \frac{\rho}{\beta}\|x\|$ on $B_r$ "
        r"($0<\rho<\tfrac12$, $\beta = \lambda_{\max}(P)$); then $|2x'Pf_1(x)| \le "
        r"2\beta\|x\|\,\|f_1(x)\| \le 2\rho\, x'x$ and $\dot V \le -(1-2\rho)x'x$: $\dot V$ is "
        r"locally **negative** definite, and the **local** result (Theorem 4.2, with quadratic "
        r"bounds for the exponential rate) applies, not the global Theorem 4.3.",
        why=r"(4.15) gives $\|f_1\| = o(\|x\|)$, not $O(\|x\|^2)$: $f_1(x) = x|x|^{1/2}$ satisfies "
        r"(4.15) but no $r$ gives the printed bound. The second step also drops the factor "
        r"$\beta$ from $\|P\|$; and a decrease that holds only on $B_r$ cannot give a global "
        "conclusion.",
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
        id="4.5-kl-decrease",
        section="4.5",
        location=r"remark after Definition 12 ($\mathcal{KL}$ bound)",
        notes_say=r"$\|x_k\| \le \beta(\|x_0\|, k)$ for all $x_0$: 'that is, the system state "
        r"decreases to 0'",
        correction=r"the *bound* $\beta(\|x_0\|, k)$ decreases to 0; $\|x_k\|$ itself need not "
        r"decrease and may first grow (by at most $\beta(s, 0)/s$). With the bound for all "
        r"$x_0$ the equilibrium is even *globally* asymptotically stable.",
        why=r"For $A = \begin{pmatrix}0.5 & 4\\ 0 & 0.5\end{pmatrix}$, $x_0 = (0, 1)$: "
        r"$\|x_1\| = \|(4, 0.5)\| > 4$, yet $\|x_k\| \le C\,0.8^k \|x_0\|$ for all $k$.",
        kind="claim",
        notebook=_NB,
    ),
    Erratum(
        id="4.5-thm46-conclusion",
        section="4.5",
        location="Theorem 4.6",
        notes_say=r"the equilibrium is **stable** if (4.26) and "
        r"$V(x_{k+1}) - V(x_k) \le -a_3(\|x_k\|)$, $a_3 \in \mathcal{K}_\infty$"
        r", hold for all $x_k$",
        correction=r"these hypotheses give **global (uniform) asymptotic stability**; stability "
        r"alone needs only $V(x_{k+1}) - V(x_k) \le 0$ (and a class $\mathcal{K}$ decrease "
        r"$a_3$ is enough for asymptotic stability).",
        why=r"Summing (4.27) gives $\sum_k a_3(\|x_k\|) \le V(x_0) < \infty$, so $x_k \to 0$ from "
        r"every $x_0$. Conversely a rotation $x_{k+1} = R x_k$ is stable with $\Delta V = 0$ for "
        r"$V = \|x\|^2$, and no $a_3 \in \mathcal{K}$ fits: the printed theorem cannot certify it.",
        kind="claim",
        notebook=_NB,
    ),
    Erratum(
        id="4.5-thm47-map",
        section="4.5",
        location="Theorem 4.7 and the sentence before it",
        notes_say=r"'linear systems we have $f(t,x) = Ax_k$'",
        correction=r"$x_{k+1} = f(k, x_k)$ with $f(k, x) = Ax$, so $x_k = A^k x_0$.",
        why=r"The map's arguments are the step $k$ and the state $x$ (4.21); $f(t, x) = Ax_k$ "
        r"mixes the continuous time $t$ with a right-hand side that does not depend on the "
        r"argument $x$.",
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
        r"$\|A\| \ge \lambda_A$ (equality for normal $A$); for a non-normal $A$ with "
        r"$\lambda_A < 1$ the Euclidean norm can grow for many steps. A valid Lyapunov function "
        r"is $V = x'Px$ with $A'PA - P = -Q$ (discrete Lyapunov equation), which exists exactly "
        r"when $\lambda_A < 1$.",
        why=r"Counterexample: $A = \begin{pmatrix}0.5 & 4\\ 0 & 0.5\end{pmatrix}$ has "
        r"$\lambda_A = 0.5$ but $\|Ae_2\| = \|(4, 0.5)\| \approx 4.03 > 0.5 = "
        r"\lambda_A\|e_2\|$.",
        kind="derivation",
        notebook=_NB,
    ),
]
