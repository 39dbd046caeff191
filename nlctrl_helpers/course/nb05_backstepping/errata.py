"""Errata of notes sections 4.6.1-4.6.2 (backstepping)."""

from nlctrl_helpers.errata import Erratum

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
        notes_say=r"$\dot V_i(\xi) = \xi\dot\xi = -k_2\xi^2$",
        correction=r"$\dot V_1(\xi) = \xi\dot\xi = -k_1\xi^2$ (the function printed as $V_i$ "
        r"is the $V_1$ of the composite $V = V_1 + \tfrac12 z^2$)",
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
        id="4.6.1-stiff",
        section="4.6.1",
        location="MATLAB simulation, figure 7",
        notes_say="'The problem is slightly stiff, so ode23 is more reliable than ode45.'",
        correction=r"The closed loop is not stiff. Along the trajectory the Jacobian's eigenvalues "
        r"stay below 30 in magnitude (about 5 after the first second), and the explicit RK45 "
        r"takes as many steps as accuracy demands (their number grows like "
        r"$\mathrm{tol}^{-1/5}$), not a stability-limited floor. At MATLAB's default tolerances "
        r"RK45 (the Dormand-Prince pair of ode45) is more accurate than RK23 (the "
        r"Bogacki-Shampine pair of ode23) in fewer steps; at rtol $= 10^{-6}$ it is more accurate "
        r"for fewer right-hand-side evaluations. ode23 is no more reliable here.",
        why=r"In $(\xi, z)$ the closed loop is linear with eigenvalues $-5 \pm i$, so the exact "
        r"solution is a matrix exponential; every solver can be measured against it.",
        kind="claim",
        notebook=_NB,
    ),
    Erratum(
        id="4.6.1-matlab-y0",
        section="4.6.1",
        location="MATLAB code for figure 7",
        notes_say=r"<code>Y0=[1.8, 7.4]';</code> ... "
        r"<code>ode23(@Ex1p1closedloop,TSPAN,YO');</code>",
        correction=r"<code>[TOUT,YOUT] = ode23(@Ex1p1closedloop,TSPAN,Y0);</code> (digit zero in "
        r"Y0; ODEFUN is never used, and the function Ex1p1closedloop is not listed in the notes: "
        r"it is the closed loop (4.29)-(4.30) with (4.33))",
        why=r"YO (letter O) is never defined, so the printed call stops with an "
        r"undefined-variable error.",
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
    Erratum(
        id="4.6.2-f0",
        section="4.6.2",
        location="general backstepping design, conclusion",
        notes_say=r"'where we assume that f(.) is C1' ... 'Theorem 4.3 can be applied and "
        r"stability established'",
        correction=r"The equilibrium $\mathbf 0$ also needs $f(0) = 0$ (true in 4.6.1: "
        r"$0^4 + \sin 0 = 0$). Otherwise the origin is not an equilibrium of the closed loop "
        r"($\dot\xi = f(0) \neq 0$ there); the design regulates to "
        r"$(\xi, \eta) = (0, -f(0))$, where $\xi = z = 0$, and Theorem 4.3 applies to that "
        r"point after shifting $\eta$.",
        why=r"$V = \tfrac12(\xi^2 + z^2)$ with $z = \eta + f(\xi) + k_1\xi$ vanishes at "
        r"$(0, -f(0))$, not at the origin, so it is not positive definite about $\mathbf 0$.",
        kind="claim",
        notebook=_NB,
    ),
]
