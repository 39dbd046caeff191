"""Errata of notes sections 4.1-4.5 (Lyapunov stability)."""

from nlctrl_helpers.errata import Erratum

_NB = "04_lyapunov_stability"

ERRATA = [
    Erratum(
        id="4.1-everywhere",
        section="4.1",
        location="second bullet of the intuitive explanation",
        notes_say="the function 'has everywhere a negative derivative with respect to time'",
        correction=r"made precise in Theorems 4.2 and 4.3: $\dot V(x) < 0$ for every $x \neq 0$ "
        r"near "
        r"the equilibrium gives asymptotic stability, and $\dot V \le 0$ already gives "
        r"stability. At the equilibrium itself $\dot V(0) = 0$ for every $C^1$ candidate.",
        why=r"$f(0) = 0$ gives $\dot V(0) = \nabla V(0)\cdot f(0) = 0$; the semidefinite case "
        r"(the pendulum's energy) is the one the later sections need.",
        category="further",
        notebook=_NB,
        kind="beyond",
        verdict="An informal bullet of the intuitive overview, right in the sense the notes make "
        "precise later; the row states it exactly (V' < 0 away from 0).",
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
        category="claim",
        notebook=_NB,
        kind="erratum",
        verdict="At p = infinity the printed sum formula is not a number; the infinity-norm is "
        "the max, its limit.",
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
        category="claim",
        notebook=_NB,
        kind="erratum",
        verdict="With s >= 0 no function is of class KL (beta(0, .) = 0 is not strictly "
        "decreasing), so the printed definition is empty.",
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
        category="claim",
        notebook=_NB,
        kind="erratum",
        verdict="Uniform stability plus (non-uniform) attractivity is not uniform asymptotic "
        "stability: x' = -x/(1+t) has both and is not UAS.",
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
        category="typo",
        notebook=_NB,
        kind="erratum",
        verdict="With exp(-b t) the bound fails at t = t_0 for late t_0, so even x' = -x would "
        "not be exponentially stable.",
    ),
    Erratum(
        id="4.2.4-hierarchy",
        section="4.2.4",
        location="sentence after Definition 9",
        notes_say="exponentially stable is stronger than asymptotically stable, "
        "'which is stronger than "
        "stable and attractive'",
        correction="by Definition 8, asymptotically stable *is* stable and attractive, and it is "
        "strictly "
        "stronger than either property alone (attractive does not even imply stable). Every "
        "implication in the chain is strict:",
        why=r"Separating examples: $\dot x_1 = x_2, \dot x_2 = -x_1$ is stable, not attractive; "
        r"Vinograd's system is attractive, not stable; $\dot x = -x^3$ is asymptotically, not "
        r"exponentially stable.",
        category="further",
        notebook=_NB,
        kind="beyond",
        verdict="Read as 'stronger than stable, and than attractive' the sentence is right; the "
        "row gives the separating examples.",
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
        why=r"As printed, 'for each $t \ge t_0$' quantifies $t$, which the bound quantifies "
        r"again ('for all $t \ge t_0$'), so it binds nothing, and $t_0$ is never quantified: "
        r"the statement is not closed. Definition 6 lets $\delta$ depend on $t_0$, so $r$ and "
        r"$\phi$ are chosen per initial time. (Read literally, the printed bound already holds "
        r"for all $t \ge t_0$, so the unstable $\dot x = x$ does not qualify.)",
        category="index",
        notebook=_NB,
        kind="erratum",
        verdict="The printed quantifier ranges over t, which the bound quantifies again, and "
        "leaves t_0 unquantified; it must range over t_0.",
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
        category="claim",
        notebook=_NB,
        kind="erratum",
        verdict="V'(t, 0) = 0 for every C1 lpdf, so the printed hypothesis V' < 0 on all of B_r "
        "can never hold and the theorem says nothing.",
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
        category="claim",
        notebook=_NB,
        kind="erratum",
        verdict="For V(t, x) the printed hypotheses hold for Massera's system, whose origin is "
        "not attractive: decrescence is needed.",
    ),
    Erratum(
        id="4.4-lyap-eq",
        section="4.4",
        location="Theorem 4.4, condition 3",
        notes_say=r"$AP + A'P = -Q$",
        correction=r"$A'P + PA = -Q$",
        why=r"$\frac{d}{dt}(x'Px) = \dot x'Px + x'P\dot x = x'(A'P + PA)x$ for $\dot x = Ax$. "
        r"The printed form is not even symmetric in general, so it cannot equal $-Q$.",
        category="typo",
        notebook=_NB,
        kind="erratum",
        verdict="AP + A'P = -Q has, for a Hurwitz A, a solution that is not positive definite; "
        "the derivative of x'Px gives A'P + PA.",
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
        category="typo",
        notebook=_NB,
        kind="erratum",
        verdict="Time-variance, f(0) - 0, A without 'at 0', and (4.15) called continuity: (4.15) "
        "is differentiability, which |x| lacks.",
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
        category="derivation",
        notebook=_NB,
        kind="erratum",
        verdict="(4.15) gives ||f_1|| = o(||x||), not the printed quadratic bound; V' is negative"
        " (not positive) definite, and only locally.",
    ),
    Erratum(
        id="4.5-def12-limit",
        section="4.5",
        location="Definition 12",
        notes_say=r"$\|x_k\| \to 0$ as $k \to 0$",
        correction=r"$\|x_k\| \to 0$ as $k \to \infty$",
        why="Attractivity is a statement about the limit of large times.",
        category="typo",
        notebook=_NB,
        kind="erratum",
        verdict="k -> 0 gives x_0, not convergence.",
    ),
    Erratum(
        id="4.5-kl-decrease",
        section="4.5",
        location=r"remark after Definition 12 ($\mathcal{KL}$ bound)",
        notes_say=r"$\|x_k\| \le \beta(\|x_0\|, k)$ for all $x_0$: 'that is, the system state "
        r"decreases to 0'",
        correction=r"the state tends to 0, not necessarily monotonically: it is the *bound* "
        r"$\beta(\|x_0\|, k)$ that decreases, and $\|x_k\|$ may first grow (by at most "
        r"$\beta(s, 0)/s$). With the bound for all $x_0$ the equilibrium is even *globally* "
        r"asymptotically stable.",
        why=r"For $A = \begin{pmatrix}0.5 & 4\\ 0 & 0.5\end{pmatrix}$, $x_0 = (0, 1)$: "
        r"$\|x_1\| = \|(4, 0.5)\| > 4$, yet $\|x_k\| \le C\,0.8^k \|x_0\|$ for all $k$.",
        category="further",
        notebook=_NB,
        kind="beyond",
        verdict="'Decreases to 0' read as 'tends to 0' is right; the row adds that ||x_k|| need "
        "not decrease monotonically.",
    ),
    Erratum(
        id="4.5-thm46-conclusion",
        section="4.5",
        location="Theorem 4.6",
        notes_say=r"the equilibrium is **stable** if (4.26) and "
        r"$V(x_{k+1}) - V(x_k) \le -a_3(\|x_k\|)$, $a_3 \in \mathcal{K}_\infty$"
        r", hold for all $x_k$",
        correction=r"the conclusion can be strengthened: these hypotheses give **global (uniform) "
        r"asymptotic stability**. Stability alone needs only $V(x_{k+1}) - V(x_k) \le 0$, "
        r"and a class $\mathcal{K}$ decrease $a_3$ is enough for asymptotic stability.",
        why=r"Summing (4.27) gives $\sum_k a_3(\|x_k\|) \le V(x_0) < \infty$, so $x_k \to 0$ "
        r"from every $x_0$. Conversely a rotation $x_{k+1} = R x_k$ is stable with "
        r"$\Delta V = 0$ for $V = \|x\|^2$; the theorem as stated, whose hypotheses are those "
        r"of asymptotic stability, does not cover it.",
        category="further",
        notebook=_NB,
        kind="beyond",
        verdict="The printed conclusion (stable) is true under the hypotheses; the row adds that "
        "they give global asymptotic stability.",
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
        category="typo",
        notebook=_NB,
        kind="erratum",
        verdict="f(t, x) = A x_k does not depend on its argument x, and the step is k, not t.",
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
        category="derivation",
        notebook=_NB,
        kind="erratum",
        verdict="||Ax|| <= lambda_A ||x|| is false for non-normal A (||A e_2|| = 4.03 > 0.5 here).",
    ),
    Erratum(
        id="4.2.4-change-of-variables",
        section="4.2.4",
        location="shift of the equilibrium to the origin",
        notes_say=r"with $\bar x = x - x_0$ 'we would have $\dot{\bar x}(t) = f(t, \bar x(t))$' "
        r"and the condition $\bar f(t, 0) = 0$",
        correction=r"$\dot{\bar x}(t) = \bar f(t, \bar x(t))$ with "
        r"$\bar f(t, \bar x) = f(t, \bar x + x_0)$, so $\bar f(t, 0) = f(t, x_0) = 0$",
        why=r"$\dot{\bar x} = \dot x = f(t, x)$ and $x = \bar x + x_0$. For $\dot x = 1 - x^2$ "
        r"and $x_0 = 1$: $\dot{\bar x} = -2\bar x - \bar x^2$, while the printed "
        r"$f(\bar x) = 1 - \bar x^2$ is not even zero at $\bar x = 0$.",
        category="derivation",
        notebook=_NB,
        kind="erratum",
        verdict="The shifted state obeys f evaluated at x-bar + x_0; f(t, x-bar) has its "
        "equilibrium still at x_0.",
    ),
    Erratum(
        id="4.2.4-def6-delta",
        section="4.2.4",
        location="Definition 6",
        notes_say=r"'for each $\epsilon > 0$ there is a $\delta$ such that "
        r"$\|x_0\| < \delta$ implies ...'; '$\epsilon$ and $\delta$ can both depend on "
        r"$t_0$'; uniformly stable 'if $\epsilon$ and $\delta$ do not depend on $t_0$'",
        correction=r"for each $\epsilon > 0$ and $t_0 \ge 0$ there is a "
        r"$\delta = \delta(\epsilon, t_0) > 0$ such that ...; uniformly stable if $\delta$ "
        r"can be chosen independent of $t_0$ ($\epsilon$ is given: it depends on nothing).",
        why=r"Without $\delta > 0$, $\delta = 0$ makes '$\|x_0\| < \delta$' impossible and the "
        r"implication vacuous, so every equilibrium would be stable, even that of "
        r"$\dot x = x$. Definitions 7 and 11 do ask $\eta(t_0) > 0$ and $\delta > 0$.",
        category="claim",
        notebook=_NB,
        kind="erratum",
        verdict="With delta = 0 allowed the printed definition calls x' = x stable.",
    ),
    Erratum(
        id="4.4.1-beta-strict",
        section="4.4.1",
        location="proof of Theorem 4.5, first bound",
        notes_say=r"for $\beta$ the largest eigenvalue of $P$, $x'Px < \beta x'x$",
        correction=r"$x'Px \le \beta x'x$, with equality along the eigenvectors of $\beta$ "
        r"(and at $x = 0$)",
        why=r"For $x$ an eigenvector of $P$ with eigenvalue $\beta$, "
        r"$x'Px = \beta x'x$ exactly; the proof only needs $\le$.",
        category="typo",
        notebook=_NB,
        kind="erratum",
        verdict="The strict inequality fails on the top eigenvector of P; only <= holds.",
    ),
    Erratum(
        id="4.2.3-def4-delta",
        section="4.2.3",
        location="Definition 4 (continuity)",
        notes_say=r"$f$ is continuous at $x_0$ 'if for every $\epsilon > 0$ there is a "
        r"$\delta$ such at $\|f(x) - f(x_0)\| < \epsilon$ whenever $\|x - x_0\| < \delta$'",
        correction=r"for every $\epsilon > 0$ there is a $\delta > 0$ such that "
        r"$\|f(x) - f(x_0)\| < \epsilon$ whenever $\|x - x_0\| < \delta$ ($\delta$ may depend "
        r"on $\epsilon$ and $x_0$).",
        why=r"With $\delta \le 0$ allowed no $x$ satisfies $\|x - x_0\| < \delta$, the "
        r"implication holds vacuously and every function is continuous everywhere: the unit "
        r"step ($1$ for $x > 0$, $0$ otherwise) would be continuous at 0, although for every "
        r"$\delta > 0$ the point $x = \delta/2$ gives a jump of 1. Definition 6 misses the same "
        r"$\delta > 0$ (4.2.4-def6-delta).",
        category="claim",
        notebook=_NB,
        kind="erratum",
        verdict="With delta = 0 allowed the printed definition calls the unit step continuous "
        "at 0.",
    ),
    Erratum(
        id="4.5-thm47-via-thm46",
        section="4.5",
        location="argument for Theorem 4.7, 'from the application of Theorem 4.6'",
        notes_say=r"Theorem 4.7 (global **exponential** stability) 'can quickly be seen ... "
        r"from the application of Theorem 4.6'; the argument ends once the two conditions of "
        r"Theorem 4.6 hold",
        correction=r"the hypotheses of Theorem 4.6 give no rate (at most global asymptotic "
        r"stability). Exponential stability needs bounds of one power $p$: "
        r"$c_1\|x\|^p \le V(x) \le c_2\|x\|^p$ and $V(x_{k+1}) - V(x_k) \le -c_3\|x_k\|^p$ give "
        r"$V(x_{k+1}) \le (1 - c_3/c_2)V(x_k)$, so "
        r"$\|x_k\| \le (c_2/c_1)^{1/p}(1 - c_3/c_2)^{k/p}\|x_0\|$. For $x_{k+1} = Ax_k$ with "
        r"$\lambda_A < 1$: $V = x'Px$ with $A'PA - P = -I$, $p = 2$, "
        r"$c_1 = \lambda_{\min}(P)$, $c_2 = \lambda_{\max}(P)$, $c_3 = 1$.",
        why=r"$x_{k+1} = x_k/(1 + x_k^2)$ with $V = |x|$ meets every hypothesis of Theorem 4.6 "
        r"($a_1 = a_2$ the identity, $a_3(r) = r^3/(1 + r^2) \in \mathcal K_\infty$) and is not "
        r"exponentially stable: $1/x_{k+1}^2 = 1/x_k^2 + 2 + x_k^2 \le 1/x_k^2 + 3$ while "
        r"$|x_k| \le 1$, so $|x_k| \ge (1/x_0^2 + 3k)^{-1/2}$, slower than any "
        r"$a|x_0|e^{-bk}$. The notes' own $a_i$ are linear ($p = 1$), so the missing step is "
        r"this one line, once the decrease itself is repaired (4.5-thm47-norm).",
        category="claim",
        notebook=_NB,
        kind="erratum",
        verdict="Theorem 4.6's hypotheses hold for x+ = x/(1+x^2), which is not exponentially "
        "stable: applying Theorem 4.6 cannot give the exponential stability of Theorem 4.7.",
    ),
]
